#pragma once
// The options every aben component shares (domain, partition, instance id, log level,
// heartbeat period, --config FILE) and how they reach CLI11.
#include <dds/dds.h>

#include <string>
#include <string_view>
#include <vector>

namespace CLI {
class App;
}

namespace aben::component {

struct CommonOptions {
  int domain = -1;          // -1: the domain of CYCLONEDDS_URI (0 unless configured)
  std::string partition;    // empty: the default partition
  std::string instance_id;  // empty: "<kind>#<pid>"
  std::string log_level = "info";
  double status_period_s = 1.0;  // heartbeat period

  dds_domainid_t dds_domain() const {
    return domain < 0 ? DDS_DOMAIN_DEFAULT : static_cast<dds_domainid_t>(domain);
  }
  std::vector<std::string> partitions() const {
    return partition.empty() ? std::vector<std::string>{} : std::vector<std::string>{partition};
  }
};

// Adds --domain, --partition, --instance, --log-level, --status-period and --config FILE
// (CLI11's config file support: TOML or INI, keys are the long option names).
void add_common_options(CLI::App& app, CommonOptions& options);

// Sets the log level and tag ("encoder#1"), filling options.instance_id when empty.
// Throws std::invalid_argument on an unknown level.
void apply_common_options(CommonOptions& options, std::string_view kind);

// "<host>" of this machine (gethostname), "unknown" when it fails.
std::string host_name();

}  // namespace aben::component
