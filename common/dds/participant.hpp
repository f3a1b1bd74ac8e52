#pragma once
// A domain participant: the root of every other entity of a process.
#include <dds/dds.h>

#include "aben/dds/entity.hpp"

namespace aben::dds {

// Whether participants use the built-in loopback configuration (CYCLONEDDS_URI is unset or
// empty): 127.0.0.1 only, no multicast, as launch_scripts/cyclonedds-loopback.xml.
bool uses_builtin_config();

class Participant {
 public:
  // DDS_DOMAIN_DEFAULT uses the domain of CYCLONEDDS_URI (0 unless configured). Without
  // CYCLONEDDS_URI the domain gets the built-in loopback configuration: leaving the host takes
  // an explicit configuration.
  explicit Participant(dds_domainid_t domain = DDS_DOMAIN_DEFAULT);

  dds_entity_t handle() const { return entity_.handle(); }
  dds_domainid_t domain() const;

 private:
  Entity entity_;
};

}  // namespace aben::dds
