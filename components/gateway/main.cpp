// aben-gateway: the ROS 2 face of an aben service (see gateway.hpp, docs/ros2.md).
#include <CLI/CLI.hpp>
#include <cstdlib>
#include <iostream>

#include "aben/util/cli_checks.hpp"
#include "component/options.hpp"
#include "gateway/gateway.hpp"

int main(int argc, char** argv) {
  using namespace aben::gateway;
  GatewayConfig cfg;
  if (const char* d = std::getenv("ROS_DOMAIN_ID"); d && *d) cfg.ros_domain = std::atoi(d);
  std::string wait_for = "encoder,decoder";
  CLI::App app{
      "aben-gateway: serves ROS 2 fetch queries (/aben/fetch_query -> /aben/fetch_instruction) with the "
      "native encoders and decoders, and publishes /diagnostics"};
  aben::component::add_common_options(app, cfg.common);
  app.add_option("--ros-domain", cfg.ros_domain,
                 "ROS 2 domain of the ROS face (default: $ROS_DOMAIN_ID or 0)")
      ->check(aben::util::finite_in(0, 232))
      ->capture_default_str();
  app.add_option("--run-id", cfg.run_id, "Id of the service's native run (default: serve-<unix time>-<pid>)");
  app.add_option("--wait-for", wait_for, "Components to wait for before serving, e.g. encoder=2,decoder=2")
      ->capture_default_str();
  app.add_option("--wait-timeout", cfg.wait_timeout_s, "Seconds to wait for --wait-for")
      ->check(aben::util::finite_in(0, 86400))
      ->capture_default_str();
  app.add_option("--window", cfg.window,
                 "Flow control: at most N queries handed over and unanswered (0: unlimited)")
      ->check(aben::util::finite_in(0, 1000000))
      ->capture_default_str();
  app.add_option("--answer-timeout", cfg.answer_timeout_s,
                 "Seconds after which an unanswered query is given up")
      ->check(aben::util::finite_in(0.1, 86400))
      ->capture_default_str();
  app.add_option("--diagnostics-period", cfg.diagnostics_period_s, "Seconds between /diagnostics messages")
      ->check(aben::util::finite_in(0.01, 3600))
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  return aben::component::run_main("aben-gateway", [&] {
    aben::component::apply_common_options(cfg.common, "gateway");
    cfg.wait_for = aben::component::parse_wait_for(wait_for);
    const GatewaySummary s = run_gateway(cfg);
    std::cerr << "aben-gateway: " << describe(s) << "\n";
    return 0;
  });
}
