#include "component/options.hpp"

#include <unistd.h>

#include <CLI/CLI.hpp>

#include "aben/util/log.hpp"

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
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
}

void apply_common_options(CommonOptions& o, std::string_view kind) {
  log::set_level(log::parse_level(o.log_level));
  if (o.instance_id.empty()) o.instance_id = std::string(kind) + "#" + std::to_string(::getpid());
  log::set_tag(o.instance_id);
}

std::string host_name() {
  char buf[256] = {0};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

}  // namespace aben::component
