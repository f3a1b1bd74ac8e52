#pragma once
// A domain participant: the root of every other entity of a process.
#include <dds/dds.h>

#include "aben/dds/entity.hpp"

namespace aben::dds {

class Participant {
 public:
  // DDS_DOMAIN_DEFAULT uses the domain of CYCLONEDDS_URI (0 unless configured).
  explicit Participant(dds_domainid_t domain = DDS_DOMAIN_DEFAULT);

  dds_entity_t handle() const { return entity_.handle(); }
  dds_domainid_t domain() const;

 private:
  Entity entity_;
};

}  // namespace aben::dds
