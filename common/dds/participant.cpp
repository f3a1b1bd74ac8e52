#include "aben/dds/participant.hpp"

#include <cstdlib>
#include <map>
#include <mutex>

#include "aben/dds/error.hpp"
#include "aben/util/log.hpp"
#include "builtin_config.hpp"

namespace aben::dds {

namespace {

bool uri_is_set() {
  const char* uri = std::getenv("CYCLONEDDS_URI");
  return uri != nullptr && *uri != '\0';
}

// Without CYCLONEDDS_URI, Cyclone would use multicast on the external interface. Creates the
// domain from the built-in loopback configuration instead, once per domain id; the domain
// lives until the process ends (deleting it would delete its participants).
dds_domainid_t ensure_domain(dds_domainid_t domain) {
  if (uri_is_set()) return domain;
  const dds_domainid_t id = domain == DDS_DOMAIN_DEFAULT ? 0 : domain;
  static std::mutex mutex;
  static std::map<dds_domainid_t, dds_entity_t> created;
  const std::lock_guard lock(mutex);
  if (created.count(id)) return id;
  const dds_entity_t d = dds_create_domain(id, detail::kBuiltinLoopbackConfig);
  if (d == DDS_RETCODE_PRECONDITION_NOT_MET) return id;  // someone in this process made it already
  created[id] = check(d, "dds_create_domain (the built-in loopback configuration)");
  log::info("CYCLONEDDS_URI is not set: DDS domain ", id,
            " uses aben's built-in loopback configuration (127.0.0.1, no multicast); set CYCLONEDDS_URI "
            "to reach other hosts");
  return id;
}

}  // namespace

bool uses_builtin_config() { return !uri_is_set(); }

Participant::Participant(dds_domainid_t domain)
    : entity_(
          check(dds_create_participant(ensure_domain(domain), nullptr, nullptr), "dds_create_participant")) {}

dds_domainid_t Participant::domain() const {
  dds_domainid_t id = 0;
  check(dds_get_domainid(entity_.handle(), &id), "dds_get_domainid");
  return id;
}

}  // namespace aben::dds
