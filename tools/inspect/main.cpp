// aben-inspect: list / echo / hz / record / play of the aben topics (see inspect.hpp).
#include <CLI/CLI.hpp>
#include <cstdlib>
#include <iostream>
#include <optional>

#include "aben/util/log.hpp"
#include "inspect/inspect.hpp"

int main(int argc, char** argv) {
  using namespace aben::inspect;
  InspectOptions o;
  std::string level = "warn";
  CLI::App app{"aben-inspect: the aben topics on a DDS domain, in the spirit of `ros2 topic`"};
  app.set_config("--config", "", "Read options from a TOML/INI file");
  app.add_option("--domain", o.domain, "DDS domain id (-1: the domain of CYCLONEDDS_URI)")
      ->capture_default_str();
  app.add_option("--partition", o.partition, "Partition of the native topics (echo, hz, record, play)");
  std::optional<int> ros_domain;
  app.add_option("--ros-domain", ros_domain,
                 "Domain of the ROS face (/aben/..., /diagnostics; default: --domain if given, else "
                 "$ROS_DOMAIN_ID, else as --domain)");
  app.add_option("--log-level", level, "debug, info, warn, error, off")->capture_default_str();
  app.require_subcommand(1);
  app.fallthrough();  // --partition etc. also after the subcommand

  double wait = 1.5;
  bool as_json = false;
  auto* list =
      app.add_subcommand("list", "Every topic with its type, writers, readers, hosts, partitions and QoS");
  list->add_option("--wait", wait, "Seconds of discovery before printing")->capture_default_str();
  list->add_flag("--json", as_json, "One JSON array instead of the table");

  std::string topic;
  EchoOptions eo;
  auto* echo_cmd = app.add_subcommand("echo", "Print the samples of TOPIC as JSON lines");
  echo_cmd->add_option("topic", topic, "Topic, e.g. aben/instruction or /aben/fetch_instruction")->required();
  echo_cmd->add_option("--count,-n", eo.count, "Stop after N samples")->capture_default_str();
  echo_cmd->add_option("--timeout", eo.timeout_s, "Stop after S seconds (0: never)")->capture_default_str();
  echo_cmd->add_flag("--full", eo.full, "Every value (images base64) instead of summaries");

  HzOptions ho;
  auto* hz_cmd = app.add_subcommand("hz", "Rate and latency of TOPIC");
  hz_cmd->add_option("topic", topic, "Topic")->required();
  hz_cmd->add_option("--period", ho.period_s, "Seconds between lines")->capture_default_str();
  hz_cmd->add_option("--duration", ho.duration_s, "Stop after S seconds (0: never)")->capture_default_str();
  hz_cmd->add_option("--window", ho.window, "Samples the rate is computed over")->capture_default_str();

  std::string file, mcap_file;
  RecordOptions ro;
  auto* rec = app.add_subcommand("record", "Record aben topics to a JSON Lines or an MCAP file");
  auto* jsonl_opt = rec->add_option("file", file, "Output file (JSON Lines)");
  auto* mcap_opt =
      rec->add_option("--mcap", mcap_file,
                      "Record to this MCAP file instead (ROS 2 profile; Foxglove and ros2 bag read it): "
                      "every native topic and the ROS face");
  jsonl_opt->excludes(mcap_opt);
  rec->add_option("--topics", ro.topics, "Topics (default: every aben topic; with --mcap also the ROS face)")
      ->delimiter(',');
  rec->add_option("--count,-n", ro.count, "Stop after N samples")->capture_default_str();
  rec->add_option("--duration", ro.duration_s, "Stop after S seconds (0: never)")->capture_default_str();

  PlayOptions po;
  auto* play_cmd = app.add_subcommand("play", "Publish a recorded file (JSON Lines or MCAP) with its timing");
  play_cmd->add_option("file", file, "Recorded file (MCAP by its magic or .mcap)")
      ->required()
      ->check(CLI::ExistingFile);
  play_cmd->add_option("--speed", po.speed, "Speed factor (0: as fast as the readers take them)")
      ->capture_default_str();
  play_cmd->add_option("--wait-readers", po.wait_readers,
                       "Matched readers before playing: N (every topic) or TOPIC=N,TOPIC=N");
  play_cmd->add_option("--wait-timeout", po.wait_timeout_s, "Seconds to wait for readers and acks")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    o.ros_domain =
        resolve_ros_domain(o.domain, app.count("--domain") > 0, ros_domain, std::getenv("ROS_DOMAIN_ID"));
    aben::log::set_level(aben::log::parse_level(level));
    aben::log::set_tag("inspect");
    if (*list) {
      const auto topics = list_topics(o, std::chrono::milliseconds(static_cast<long>(wait * 1000)));
      if (as_json) {
        nlohmann::json j = nlohmann::json::array();
        for (const auto& t : topics) j.push_back(t.to_json());
        std::cout << j.dump(2) << "\n";
      } else {
        print_topics(std::cout, topics);
      }
    } else if (*echo_cmd) {
      echo(o, topic, eo, std::cout);
    } else if (*hz_cmd) {
      const auto s = hz(o, topic, ho, std::cout);
      std::cout << "samples=" << s.samples << " rate_hz=" << s.rate_hz
                << " latency_mean_ms=" << s.latency_mean_ms << " latency_max_ms=" << s.latency_max_ms << "\n";
    } else if (*rec) {
      if (file.empty() == mcap_file.empty())
        throw std::invalid_argument("record: give a FILE or --mcap FILE");
      const std::size_t n = mcap_file.empty() ? record(o, file, ro) : record_mcap(o, mcap_file, ro);
      std::cout << "recorded=" << n << "\n";  // only once done: a failed command prints no count
    } else if (*play_cmd) {
      const std::size_t n = play(o, file, po);
      std::cout << "played=" << n << "\n";
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "aben-inspect: error: " << e.what() << "\n";
    return 1;
  }
}
