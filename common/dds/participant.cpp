#include "aben/dds/participant.hpp"

#include "aben/dds/error.hpp"

namespace aben::dds {

Participant::Participant(dds_domainid_t domain)
    : entity_(check(dds_create_participant(domain, nullptr, nullptr), "dds_create_participant")) {}

dds_domainid_t Participant::domain() const {
  dds_domainid_t id = 0;
  check(dds_get_domainid(entity_.handle(), &id), "dds_get_domainid");
  return id;
}

}  // namespace aben::dds
