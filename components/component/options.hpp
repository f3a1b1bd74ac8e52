#pragma once
// The options every aben component shares (domain, partition, instance id, log level,
// heartbeat period, --config FILE) and how they reach CLI11.
#include <dds/dds.h>

#include <exception>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace CLI {
class App;
}

namespace aben::component {

struct WorkShareOptions;
struct WorkerOptions;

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

// Adds --dead-after, --stale-after and --stall-after (seconds) of the work share among the workers of `kind`.
void add_work_share_options(CLI::App& app, WorkShareOptions& share, std::string_view kind);

// Adds --batch N (inputs per model call) and --batch-wait MS (dynamic batching: how long a
// worker with fewer than N inputs queued waits for more, from the oldest; 0 = never).
void add_batch_options(CLI::App& app, WorkerOptions& worker);

void print_error(std::string_view program, const std::exception& e);

// The body of a component's main(): returns its exit code (what the body returns, 0 for a
// void body), or 1 after printing "<program>: error: <what>" for an exception.
template <typename Body>
int run_main(std::string_view program, Body&& body) {
  try {
    if constexpr (std::is_void_v<std::invoke_result_t<Body>>) {
      body();
      return 0;
    } else {
      return body();
    }
  } catch (const std::exception& e) {
    print_error(program, e);
    return 1;
  }
}
// "<host>" of this machine (gethostname), "unknown" when it fails.
std::string host_name();

}  // namespace aben::component
