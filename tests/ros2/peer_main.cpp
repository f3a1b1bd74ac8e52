// aben-ros2-peer: a ROS 2 client of aben-gateway on Fast DDS. Sends the samples of one split of an
// aben data set as aben_msgs/FetchQuery, one at a time, each with its own header, waits for each
// FetchInstruction and prints one JSON line per answer. Exit status 1 when an answer did not come
// in time or did not carry the query's header, 2 on a setup error.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "fastdds_peer.hpp"
#include "query_samples.hpp"

namespace {

using aben::ros2::HeartbeatPiggyback;
using aben::ros2::QueryQos;
using std_msgs::msg::dds_::Header_;

struct PeerConfig {
  std::string dataset_dir;
  std::string split = "test";
  std::size_t limit = 20;
  int domain_id = 0;
  QueryQos qos = QueryQos::kDefault;
  bool heartbeat_piggyback = false;  // Fast DDS piggybacks by default; see HeartbeatPiggyback
  double answer_timeout_s = 60;
  double match_timeout_s = 30;
  int query_readers = 1;  // matched readers of the queries to wait for before the first
  std::string out_path;   // empty: stdout
};

std::chrono::milliseconds to_ms(double seconds) {
  return std::chrono::milliseconds(static_cast<long long>(seconds * 1000));
}

// CLOCK_REALTIME now, strictly later than `previous`: every query gets its own stamp.
builtin_interfaces::msg::dds_::Time_ next_stamp(const builtin_interfaces::msg::dds_::Time_& previous) {
  const auto now_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                          std::chrono::system_clock::now().time_since_epoch())
                          .count();
  const long long previous_ns = previous.sec_() * 1000000000LL + previous.nanosec_();
  const long long ns = now_ns > previous_ns ? now_ns : previous_ns + 1;
  builtin_interfaces::msg::dds_::Time_ stamp;
  stamp.sec_(static_cast<int32_t>(ns / 1000000000LL));
  stamp.nanosec_(static_cast<uint32_t>(ns % 1000000000LL));
  return stamp;
}

bool same_header(const Header_& a, const Header_& b) {
  return a.stamp_().sec_() == b.stamp_().sec_() && a.stamp_().nanosec_() == b.stamp_().nanosec_() &&
         a.frame_id_() == b.frame_id_();
}

nlohmann::json header_json(const Header_& h) {
  return {{"stamp", {{"sec", h.stamp_().sec_()}, {"nanosec", h.stamp_().nanosec_()}}},
          {"frame_id", h.frame_id_()}};
}

int run_peer(const PeerConfig& config) {
  const auto samples = aben::ros2::load_query_samples(config.dataset_dir, config.split, config.limit);
  if (samples.empty()) throw std::runtime_error("no " + config.split + " samples in " + config.dataset_dir);
  std::ofstream out_file;
  if (!config.out_path.empty()) {
    out_file.open(config.out_path);
    if (!out_file) throw std::runtime_error(config.out_path + ": cannot write");
  }
  std::ostream& out = config.out_path.empty() ? std::cout : out_file;
  const char* qos_name = config.qos == QueryQos::kSensorData ? "sensor" : "default";

  aben::ros2::FetchPeer peer(config.domain_id, config.qos,
                             config.heartbeat_piggyback ? HeartbeatPiggyback::kOn : HeartbeatPiggyback::kOff);
  const auto start = std::chrono::steady_clock::now();
  if (!peer.wait_for_gateway(to_ms(config.match_timeout_s), config.query_readers)) {
    std::cerr << "aben-ros2-peer: no gateway (or fewer than " << config.query_readers
              << " readers of the queries) matched on domain " << config.domain_id << " within "
              << config.match_timeout_s << " s\n";
    return 1;
  }
  std::cerr << "aben-ros2-peer: gateway matched on domain " << config.domain_id << " after "
            << std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - start)
                   .count()
            << " ms; queries to send: " << samples.size() << " (qos " << qos_name
            << (config.heartbeat_piggyback ? ", heartbeat piggyback" : "") << ")\n";

  // Query ids unique across peer runs (the pid): a gateway may well remember the ids it saw.
  const std::string id_prefix = "fastdds-" + std::to_string(::getpid()) + "-";
  builtin_interfaces::msg::dds_::Time_ stamp;
  int failures = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    auto query = aben::ros2::make_fetch_query(samples[i]);
    stamp = next_stamp(stamp);
    Header_ header;
    header.stamp_(stamp);
    header.frame_id_("camera_" + std::to_string(i));
    query.header_(header);
    query.image_().header_(header);
    query.query_id_(id_prefix + std::to_string(i));

    const auto sent = std::chrono::steady_clock::now();
    peer.send(query);
    const auto answer = peer.wait_for_answer(query.query_id_(), to_ms(config.answer_timeout_s));
    if (!answer) {
      std::cerr << "aben-ros2-peer: no answer to " << query.query_id_() << " (sample " << samples[i].sample_id
                << ") within " << config.answer_timeout_s << " s\n";
      return 1;
    }
    const bool header_equal = same_header(answer->header_(), header);
    if (!header_equal) {
      ++failures;
      std::cerr << "aben-ros2-peer: the answer to " << query.query_id_() << " carries header "
                << header_json(answer->header_()).dump() << ", not the query's " << header_json(header).dump()
                << "\n";
    }
    out << nlohmann::json{{"sample_id", samples[i].sample_id},
                          {"query_id", answer->query_id_()},
                          {"qos", qos_name},
                          {"header", header_json(answer->header_())},
                          {"header_equal", header_equal},
                          {"instruction", answer->instruction_()},
                          {"log_probability", answer->log_probability_()},
                          {"model_id", answer->model_id_()},
                          {"latency_ms",
                           std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - sent)
                               .count()}}
               .dump()
        << std::endl;
  }
  return failures == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  PeerConfig config;
  if (const char* domain = std::getenv("ROS_DOMAIN_ID"); domain != nullptr && *domain != '\0')
    config.domain_id = std::atoi(domain);
  CLI::App app{"aben-ros2-peer: a ROS 2 client of aben-gateway on Fast DDS (loopback only)"};
  app.add_option("--dataset", config.dataset_dir, "aben data set folder (annotations.json, images/)")
      ->required();
  app.add_option("--split", config.split, "split whose samples are sent")->capture_default_str();
  app.add_option("--limit", config.limit, "send the first N samples of the split (0: all)")
      ->capture_default_str();
  app.add_option("--domain", config.domain_id, "ROS 2 domain id (default: $ROS_DOMAIN_ID, else 0)")
      ->check(CLI::Range(0, 232));
  app.add_option("--qos", config.qos,
                 "query QoS: default (reliable, keep last 10) or sensor (best effort, keep last 5)")
      ->transform(CLI::CheckedTransformer(std::map<std::string, QueryQos>{
          {"default", QueryQos::kDefault}, {"sensor", QueryQos::kSensorData}}));
  app.add_option("--timeout", config.answer_timeout_s, "seconds to wait for each answer")
      ->capture_default_str();
  app.add_option("--match-timeout", config.match_timeout_s, "seconds to wait for the gateway to match")
      ->capture_default_str();
  app.add_option("--query-readers", config.query_readers,
                 "wait until this many readers of the queries have matched (a recorder beside the gateway)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_flag("--heartbeat-piggyback", config.heartbeat_piggyback,
               "piggyback HEARTBEATs on the query's fragments, as Fast DDS does by default (the gateway then "
               "misses a fresh peer's first query now and then; fastdds_peer.hpp)");
  app.add_option("--out", config.out_path, "write the JSON lines here (default: stdout)");
  CLI11_PARSE(app, argc, argv);
  try {
    return run_peer(config);
  } catch (const std::exception& e) {
    std::cerr << "aben-ros2-peer: " << e.what() << "\n";
    return 2;
  }
}
