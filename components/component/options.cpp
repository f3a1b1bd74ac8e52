#include "component/options.hpp"

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <iostream>

#include "aben/util/cli_checks.hpp"
#include "aben/util/log.hpp"
#include "component/work_share.hpp"
#include "component/worker.hpp"

namespace aben::component {

void add_common_options(CLI::App& app, CommonOptions& o) {
  app.set_config("--config", "", "Read options from a TOML/INI file (keys = long option names)");
  app.add_option("--domain", o.domain, "DDS domain id (-1: the domain of CYCLONEDDS_URI)")
      ->capture_default_str();
  app.add_option("--partition", o.partition, "DDS partition of every topic (empty: the default partition)");
  app.add_option("--instance", o.instance_id, "Instance id in heartbeats and logs (default: <kind>#<pid>)");
  app.add_option("--log-level", o.log_level, "debug, info, warn, error or off")
      ->check(CLI::IsMember({"debug", "info", "warn", "error", "off"}))
      ->capture_default_str();
  app.add_option("--status-period", o.status_period_s, "Seconds between heartbeats on aben/component_status")
      ->check(util::finite_in(0.001, 3600))
      ->capture_default_str();
}

void apply_common_options(CommonOptions& o, std::string_view kind) {
  log::set_level(log::parse_level(o.log_level));
  if (o.instance_id.empty()) o.instance_id = std::string(kind) + "#" + std::to_string(::getpid());
  log::set_tag(o.instance_id);
}

void add_work_share_options(CLI::App& app, WorkShareOptions& share, std::string_view kind) {
  const std::string peers(kind);
  auto seconds_to = [](std::chrono::milliseconds& out) {
    return [&out](double s) { out = std::chrono::milliseconds(static_cast<long>(s * 1000)); };
  };
  auto seconds_of = [](std::chrono::milliseconds ms) { return CLI::detail::to_string(ms.count() / 1000.0); };
  app.add_option_function<double>("--dead-after", seconds_to(share.dead_after),
                                  "Seconds without heartbeat before a peer " + peers + " counts as dead")
      ->check(util::finite_in(0.01, 86400))
      ->default_str(seconds_of(share.dead_after));
  app.add_option_function<double>("--stale-after", seconds_to(share.stale_after),
                                  "Seconds before a request parked for a peer is claimed (0: never)")
      ->check(util::finite_in(0, 86400))
      ->default_str(seconds_of(share.stale_after));
  app.add_option_function<double>("--stall-after", seconds_to(share.stall_after),
                                  "Seconds a live peer " + peers +
                                      " may show no output before its parked requests are claimed (0: never)")
      ->check(util::finite_in(0, 86400))
      ->default_str(seconds_of(share.stall_after));
}

void add_batch_options(CLI::App& app, WorkerOptions& w) {
  app.add_option("--batch", w.batch, "Samples per model call")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option_function<int>(
         "--batch-wait", [&w](int ms) { w.batch_wait = std::chrono::milliseconds(ms); },
         "Milliseconds to wait for more queued samples (up to --batch) after the oldest arrived; 0: never "
         "wait")
      ->check(CLI::Range(0, 10000))
      ->default_str(std::to_string(w.batch_wait.count()));
}

void print_error(std::string_view program, const std::exception& e) {
  std::cerr << program << ": error: " << e.what() << std::endl;
}

std::string host_name() {
  char buf[256] = {0};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

}  // namespace aben::component
