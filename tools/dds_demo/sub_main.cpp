// aben-demo-sub: receives and verifies demo fetch queries, then prints a summary.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <string>

#include "aben/util/log.hpp"
#include "demo.hpp"

int main(int argc, char** argv) {
  aben::demo::SubscriberConfig c;
  std::string level = "info";
  bool no_verify = false;
  CLI::App app{"Receives demo fetch queries over DDS, verifies each image, prints a summary"};
  app.add_option("--domain", c.domain, "DDS domain id (-1: the default of CYCLONEDDS_URI)");
  app.add_option("--partition", c.partition, "DDS partition (empty: the default partition)");
  app.add_option("--count", c.count, "stop after this many good queries (0: at the end-of-run marker)");
  app.add_option("--idle-timeout", c.idle_seconds, "stop after this many seconds without traffic (0: never)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--max-samples", c.max_samples, "reader resource limit in samples (<= 0: unlimited)");
  app.add_flag("--no-verify", no_verify, "do not regenerate and compare the images");
  app.add_option("--log-level", level, "debug, info, warn, error or off");
  // --rate is accepted for symmetry with aben-demo-pub; the subscriber takes what comes.
  double unused_rate = 0;
  app.add_option("--rate", unused_rate, "ignored (the publisher sets the rate)");
  CLI11_PARSE(app, argc, argv);
  try {
    aben::log::set_level(aben::log::parse_level(level));
    aben::log::set_tag("demo-sub");
    c.verify = !no_verify;
    const auto s = aben::demo::run_subscriber(c);
    std::printf("aben-demo-sub: %s\n", aben::demo::format_summary(s).c_str());
    std::fflush(stdout);
    return s.ok() || s.interrupted ? 0 : 2;
  } catch (const std::exception& e) {
    aben::log::error(e.what());
    return 1;
  }
}
