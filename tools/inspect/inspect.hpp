#pragma once
// aben-inspect, in the spirit of `ros2 topic`:
//   list           every topic on the domain with its type, writers, readers, hosts and QoS,
//                  from the DDS built-in topics (DCPSPublication / DCPSSubscription, hosts
//                  from DCPSParticipant's __Hostname property)
//   echo TOPIC     samples as JSON lines (images and maps summarised; --full for everything)
//   hz TOPIC       message rate and latency (now - the sample's time stamp)
//   record FILE    aben topics to a JSON Lines file ({"topic", "t_ns", "sample"} per line)
//   record --mcap FILE
//                  aben topics to an MCAP file (ROS 2 profile, the CDR bytes as received; Foxglove
//                  and `ros2 bag` read it: mcap_record.cpp, docs/components.md)
//   play FILE      a recorded file (either kind) back onto the topics, with the recorded timing
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace aben::inspect {

struct InspectOptions {
  int domain = -1;        // the native topics' domain (-1: CYCLONEDDS_URI's)
  std::string partition;  // of the native topics, for echo / hz / record / play
  int ros_domain = -1;    // the ROS face's domain (ROS_DOMAIN_ID; -1: CYCLONEDDS_URI's); no partition
};

struct TopicInfo {
  std::string name;      // the ROS face by its ROS name ("/aben/fetch_query"), others as on the wire
  std::string dds_name;  // as on the wire ("rt/aben/fetch_query")
  std::string type;
  int writers = 0, readers = 0;
  std::set<std::string> hosts;       // "host (process pid)" of every endpoint's participant
  std::set<std::string> qos;         // "reliable keep_all volatile" of every endpoint
  std::set<std::string> partitions;  // partitions of every endpoint ("" = default)
  nlohmann::json to_json() const;
};

// The ROS face's domain: --ros-domain when given, else --domain when given, else ROS_DOMAIN_ID
// when set (as aben-gateway), else the native default. Throws std::invalid_argument for a
// ROS_DOMAIN_ID that is not a number.
int resolve_ros_domain(int domain, bool domain_given, std::optional<int> ros_domain,
                       const char* ros_domain_id_env);

// Discovers for `wait` (endpoints arrive asynchronously) on the native domain and, when it
// differs, the ROS face's, then returns every topic seen, sorted by name; the built-in topics and
// this tool's own participants are left out.
std::vector<TopicInfo> list_topics(const InspectOptions& options, std::chrono::milliseconds wait);
void print_topics(std::ostream& out, const std::vector<TopicInfo>& topics);

// The aben topic names (common/dds/topics.hpp); throws std::invalid_argument naming the
// known ones for any other name.
const std::vector<std::string>& aben_topics();
void require_aben_topic(const std::string& name);

struct EchoOptions {
  std::size_t count = 0;  // stop after N samples (0: until stopped)
  double timeout_s = 0;   // stop after S seconds (0: never)
  bool full = false;      // every value, images base64
};
// Prints one JSON object per sample; returns how many were printed.
std::size_t echo(const InspectOptions& options, const std::string& topic, const EchoOptions& echo,
                 std::ostream& out);

struct HzOptions {
  double period_s = 1.0;     // one line per period
  double duration_s = 0;     // 0: until stopped
  std::size_t window = 100;  // samples the rate is computed over
};
struct HzStats {
  std::size_t samples = 0;
  double rate_hz = 0;                              // over the last `window` samples
  double latency_mean_ms = 0, latency_max_ms = 0;  // now - time stamp of the sample
};
// Prints "rate 12.3 Hz  latency mean 4.5 ms max 9.1 ms  (n samples)" per period; returns the
// totals of the whole run.
HzStats hz(const InspectOptions& options, const std::string& topic, const HzOptions& hz, std::ostream& out);

struct RecordOptions {
  std::vector<std::string> topics;  // empty: every aben topic
  std::size_t count = 0;            // stop after N samples in all (0: until stopped)
  double duration_s = 0;            // 0: until stopped
};
// Returns the number of samples recorded.
std::size_t record(const InspectOptions& options, const std::filesystem::path& file,
                   const RecordOptions& record);
// The same topics to an MCAP file: one channel per topic (native topics under their names with
// omgidl schemas, the ROS face under its ROS names with ros2msg schemas), every sample's CDR
// bytes as received, log_time = receive time, publish_time = the writer's source timestamp.
// Topics may be named natively ("aben/fetch_query"), by ROS name ("/aben/fetch_query") or by the
// ROS face's DDS name ("rt/aben/fetch_query"). Returns the number of messages recorded.
std::size_t record_mcap(const InspectOptions& options, const std::filesystem::path& file,
                        const RecordOptions& record);

struct PlayOptions {
  double speed = 1.0;  // 2 = twice as fast; 0 = as fast as the readers take them
  // Matched readers before playing: "N" for every topic, or per topic
  // "aben/fetch_query=2,aben/run_control=1" (topics not named: 0).
  std::string wait_readers;
  double wait_timeout_s = 30;
};
// Plays JSON Lines, or MCAP (is_mcap_file) through play_mcap.
std::size_t play(const InspectOptions& options, const std::filesystem::path& file, const PlayOptions& play);
// MCAP by its magic, or by the extension .mcap (so a damaged one gets the MCAP reader's message).
bool is_mcap_file(const std::filesystem::path& file);
// The messages of an MCAP file's channels whose topics are aben's (and whose schema names match
// the topic's type), decoded, validated and written in file order with the recorded log_time
// spacing; channels of other topics are skipped with a warning, and so are messages that do
// not decode. A malformed file throws mcap::FormatError saying what and where.
std::size_t play_mcap(const InspectOptions& options, const std::filesystem::path& file,
                      const PlayOptions& play);

}  // namespace aben::inspect
