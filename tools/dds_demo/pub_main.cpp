// aben-demo-pub: publishes demo fetch queries (640x480 rgb8 scenes) over DDS.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "aben/util/log.hpp"
#include "demo.hpp"

int main(int argc, char** argv) {
  aben::demo::PublisherConfig c;
  std::string level = "info";
  std::vector<std::string> malformed;
  bool no_progress = false;
  CLI::App app{"Publishes demo fetch queries with synthetic 640x480 rgb8 images over DDS"};
  app.add_option("--domain", c.domain, "DDS domain id (-1: the default of CYCLONEDDS_URI)");
  app.add_option("--partition", c.partition, "DDS partition (empty: the default partition)");
  app.add_option("--count", c.count, "number of queries")->check(CLI::NonNegativeNumber);
  app.add_option("--rate", c.rate_hz, "queries per second (0: as fast as the readers take them)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--width", c.width, "image width")->check(CLI::Range(64, 8192));
  app.add_option("--height", c.height, "image height")->check(CLI::Range(48, 8192));
  app.add_option("--run-id", c.run_id, "run id of the queries");
  app.add_option("--wait-readers", c.wait_readers, "readers to wait for before publishing");
  app.add_option("--wait-timeout", c.wait_seconds, "seconds to wait for readers and for acknowledgements");
  app.add_option("--inject-malformed", malformed, "raw malformed samples to send after the first query")
      ->check(CLI::IsMember({"length", "box", "nan"}));
  app.add_flag("--no-progress", no_progress, "no progress bar");
  app.add_flag("--unregister", c.unregister, "unregister each query's instance after writing it (long runs)");
  app.add_option("--log-level", level, "debug, info, warn, error or off");
  CLI11_PARSE(app, argc, argv);
  try {
    aben::log::set_level(aben::log::parse_level(level));
    aben::log::set_tag("demo-pub");
    for (const auto& m : malformed) c.malformed.push_back(aben::demo::parse_malformed(m));
    c.progress = !no_progress;
    const auto s = aben::demo::run_publisher(c);
    std::printf("aben-demo-pub: %s\n", aben::demo::format_summary(s).c_str());
    return s.acked || s.interrupted ? 0 : 1;
  } catch (const std::exception& e) {
    aben::log::error(e.what());
    return 1;
  }
}
