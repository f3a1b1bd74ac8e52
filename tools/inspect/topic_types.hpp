#pragma once
// The typed endpoints behind aben-inspect's commands: which domain type each aben topic carries
// (with_type), readers that give samples as JSON, writers that publish JSON or serialized CDR
// samples through the same validation as the components. Internal to tools/inspect.
#include <chrono>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "aben/dds/dds.hpp"
#include "aben/dds/serialized.hpp"
#include "aben/util/log.hpp"
#include "component/msg_json.hpp"
#include "inspect/inspect.hpp"
#include "inspect/ros_json.hpp"

namespace aben::inspect::detail {

using json = nlohmann::json;
using component::JsonDetail;

inline dds_domainid_t domain_of(int d) { return d < 0 ? DDS_DOMAIN_DEFAULT : static_cast<dds_domainid_t>(d); }
inline std::vector<std::string> parts_of(const std::string& p) {
  return p.empty() ? std::vector<std::string>{} : std::vector<std::string>{p};
}

// Every topic aben-inspect knows: the native ones (dds::topics::kAll), then the ROS face
// (dds::topics::kRosFace).
inline const std::vector<const dds::TopicInfo*>& every_topic() {
  static const std::vector<const dds::TopicInfo*> rows = [] {
    std::vector<const dds::TopicInfo*> v;
    for (const auto& row : dds::topics::kAll) v.push_back(&row);
    for (const auto& row : dds::topics::kRosFace) v.push_back(&row);
    return v;
  }();
  return rows;
}

// The row of a topic named natively ("aben/fetch_query"), by its ROS name ("/aben/fetch_query")
// or by the ROS face's DDS name ("rt/aben/fetch_query"); nullptr for none.
inline const dds::TopicInfo* find_any_topic(const std::string& name) {
  for (const auto* row : every_topic())
    if (row->name == name || dds::ros_name(*row) == name) return row;
  return nullptr;
}
inline const dds::TopicInfo& require_any_topic(const std::string& name) {
  if (const auto* row = find_any_topic(name)) return *row;
  std::string known;
  for (const auto* row : every_topic()) known += (known.empty() ? "" : ", ") + dds::ros_name(*row);
  throw std::invalid_argument("unknown topic '" + name + "' (aben topics: " + known + ")");
}

// The ROS face lives on the ROS domain and the default partition; native topics on --domain and
// --partition.
inline dds_domainid_t domain_for(const InspectOptions& o, const dds::TopicInfo& row) {
  return domain_of(dds::is_ros_face(row) ? o.ros_domain : o.domain);
}
inline std::vector<std::string> partitions_for(const InspectOptions& o, const dds::TopicInfo& row) {
  return dds::is_ros_face(row) ? std::vector<std::string>{} : parts_of(o.partition);
}

// The participants of a command: one on the native domain and, only when the ROS face's domain
// differs, one there. The native one comes first: Cyclone gives a participant of
// DDS_DOMAIN_DEFAULT the process's first domain when one exists.
class Participants {
 public:
  explicit Participants(const InspectOptions& o) : native_(domain_of(o.domain)) {
    if (o.ros_domain != o.domain) ros_.emplace(domain_of(o.ros_domain));
  }
  dds::Participant& native() { return native_; }
  dds::Participant& of(const dds::TopicInfo& row) { return dds::is_ros_face(row) && ros_ ? *ros_ : native_; }

 private:
  dds::Participant native_;
  std::optional<dds::Participant> ros_;
};

// Calls f(std::type_identity<T>{}) with the domain type of a topic's DDS name.
template <typename F>
auto with_type(const std::string& topic, F&& f) {
  namespace t = dds::topics;
  if (topic == t::kFetchQuery.name) return f(std::type_identity<msg::FetchQuery>{});
  if (topic == t::kEncodedFeatures.name) return f(std::type_identity<msg::EncodedFeatures>{});
  if (topic == t::kInstruction.name) return f(std::type_identity<msg::Instruction>{});
  if (topic == t::kMetricReport.name) return f(std::type_identity<msg::MetricReport>{});
  if (topic == t::kComponentStatus.name) return f(std::type_identity<msg::ComponentStatus>{});
  if (topic == t::kRunControl.name) return f(std::type_identity<msg::RunControl>{});
  if (topic == t::kRosFetchQuery.name) return f(std::type_identity<msg::ros::FetchQuery>{});
  if (topic == t::kRosFetchInstruction.name) return f(std::type_identity<msg::ros::FetchInstruction>{});
  if (topic == t::kRosDiagnostics.name) return f(std::type_identity<msg::ros::DiagnosticArray>{});
  require_any_topic(topic);  // throws for a name that is not aben's
  throw std::invalid_argument("'" + topic + "' is not a DDS topic name (use " +
                              std::string(require_any_topic(topic).name) + ")");
}

template <typename T>
constexpr bool kRosFace =
    std::is_same_v<T, msg::ros::FetchQuery> || std::is_same_v<T, msg::ros::FetchInstruction> ||
    std::is_same_v<T, msg::ros::DiagnosticArray>;

template <typename T>
json json_of(const T& m, JsonDetail detail) {
  if constexpr (kRosFace<T>)
    return inspect::to_json(m, detail);
  else
    return component::to_json(m, detail);
}

template <typename T>
constexpr bool kPerRequest = std::is_same_v<T, msg::FetchQuery> || std::is_same_v<T, msg::EncodedFeatures> ||
                             std::is_same_v<T, msg::Instruction>;

// QoS of a tool's readers, from the topic table: record reads every sample as an observer
// (nothing lost, never throttling the pipeline's writers); echo and hz as a monitor (the newest
// samples of lossless topics). play writes as the topic's writers do.
template <typename T>
dds::Qos reader_qos_of(bool lossless) {
  return dds::reader_qos(dds::MessageTraits<T>::kTopic,
                         lossless ? dds::ReaderRole::kObserver : dds::ReaderRole::kMonitor);
}

template <typename T>
std::int64_t stamp_of(const T& m) {
  if constexpr (kRosFace<T>)
    return stamp_ns(m.header);
  else if constexpr (std::is_same_v<T, msg::MetricReport>)
    return m.report_time_ns;
  else if constexpr (std::is_same_v<T, msg::ComponentStatus>)
    return m.status_time_ns;
  else if constexpr (std::is_same_v<T, msg::RunControl>)
    return m.time_ns;
  else
    return m.capture_time_ns;
}

struct AnyReader {
  virtual ~AnyReader() = default;
  virtual dds_entity_t condition() const = 0;
  virtual const std::string& topic() const = 0;
  // Valid samples as JSON, plus how many were rejected.
  virtual std::vector<json> take_json(JsonDetail detail, std::size_t* rejected) = 0;
};

template <typename T>
struct TypedReader : AnyReader {
  TypedReader(dds::Participant& p, const std::string& name, const std::vector<std::string>& parts,
              bool lossless)
      : topic_(p, name), reader_(p, topic_, reader_qos_of<T>(lossless), parts) {}
  dds_entity_t condition() const override { return reader_.data_condition(); }
  const std::string& topic() const override { return topic_.name(); }
  std::vector<json> take_json(JsonDetail detail, std::size_t* rejected) override {
    std::vector<json> out;
    for (;;) {
      auto got = reader_.take();
      if (got.samples.empty() && got.rejected.empty()) break;
      for (const auto& r : got.rejected) log::warn(r);
      if (rejected) *rejected += got.rejected.size();
      for (const auto& s : got.samples) out.push_back(json_of(s, detail));
    }
    return out;
  }
  dds::Topic<T> topic_;
  dds::Reader<T> reader_;
};

inline std::unique_ptr<AnyReader> make_reader(dds::Participant& p, const std::string& topic,
                                              const std::vector<std::string>& parts, bool lossless) {
  return with_type(topic, [&](auto tag) -> std::unique_ptr<AnyReader> {
    using T = typename decltype(tag)::type;
    return std::make_unique<TypedReader<T>>(p, topic, parts, lossless);
  });
}

struct AnyWriter {
  virtual ~AnyWriter() = default;
  virtual void write(const json& sample) = 0;  // throws std::invalid_argument
  // A sample serialized as on the wire (encapsulation header + CDR): decoded, validated like a
  // received sample, then written; throws std::invalid_argument when it does not fit the type.
  virtual void write_cdr(std::span<const std::uint8_t> cdr) = 0;
  virtual bool wait_readers(std::uint32_t n, std::chrono::nanoseconds t) = 0;
  virtual bool wait_acks(std::chrono::nanoseconds t) = 0;
};

template <typename T>
struct TypedWriter : AnyWriter {
  TypedWriter(dds::Participant& p, const std::string& name, const std::vector<std::string>& parts)
      : topic_(p, name), writer_(p, topic_, dds::writer_qos(dds::MessageTraits<T>::kTopic), parts) {}
  void write(const json& sample) override {
    if constexpr (kRosFace<T>)
      throw std::invalid_argument("JSON Lines do not carry the ROS face (record it with --mcap)");
    else
      write_value(component::from_json<T>(sample));
  }
  void write_cdr(std::span<const std::uint8_t> cdr) override {
    const dds::DecodedSample decoded(dds::RawTraits<typename dds::MessageTraits<T>::Raw>::descriptor(), cdr);
    write_value(dds::from_msg(*static_cast<const typename dds::MessageTraits<T>::Raw*>(decoded.get())));
  }
  void write_value(const T& m) {
    for (;;) {
      try {
        if constexpr (kPerRequest<T>)
          writer_.write_and_unregister(m);
        else
          writer_.write(m);
        return;
      } catch (const dds::Error& e) {
        if (e.code() != DDS_RETCODE_TIMEOUT) throw;
        log::warn("play: '", topic_.name(), "' readers are behind; retrying");
      }
    }
  }
  bool wait_readers(std::uint32_t n, std::chrono::nanoseconds t) override {
    return writer_.wait_for_readers(n, t);
  }
  bool wait_acks(std::chrono::nanoseconds t) override { return writer_.wait_for_acks(t); }
  dds::Topic<T> topic_;
  dds::Writer<T> writer_;
};

inline std::unique_ptr<AnyWriter> make_writer(dds::Participant& p, const std::string& topic,
                                              const std::vector<std::string>& parts) {
  return with_type(topic, [&](auto tag) -> std::unique_ptr<AnyWriter> {
    using T = typename decltype(tag)::type;
    return std::make_unique<TypedWriter<T>>(p, topic, parts);
  });
}

// The generated type of an aben topic (its idlc descriptor).
inline const dds_topic_descriptor_t* descriptor_of(const std::string& topic) {
  return with_type(topic, [](auto tag) {
    using T = typename decltype(tag)::type;
    return dds::RawTraits<typename dds::MessageTraits<T>::Raw>::descriptor();
  });
}

// play's --wait-readers: "N" (every topic: key "") or "TOPIC=N,TOPIC=N", keyed by DDS topic name
// (a ROS name is accepted for the ROS face).
inline std::map<std::string, int> parse_wait_readers(const std::string& text) {
  std::map<std::string, int> want;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    const auto eq = item.find('=');
    const std::string t = eq == std::string::npos ? "" : item.substr(0, eq);
    const std::string key = t.empty() ? "" : std::string(require_any_topic(t).name);  // DDS names
    try {
      want[key] = std::stoi(eq == std::string::npos ? item : item.substr(eq + 1));
    } catch (const std::exception&) {
      throw std::invalid_argument("--wait-readers: bad count in '" + item + "'");
    }
  }
  return want;
}
inline int readers_wanted(const std::map<std::string, int>& want, const std::string& topic) {
  if (const auto it = want.find(topic); it != want.end()) return it->second;
  if (const auto it = want.find(""); it != want.end()) return it->second;
  return 0;
}

inline std::chrono::nanoseconds seconds(double s) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(s));
}

// play's wait before the first sample: each writer (by DDS topic name) until it has the readers
// --wait-readers asks of its topic; throws at the timeout.
inline void wait_for_play_readers(const std::map<std::string, std::unique_ptr<AnyWriter>>& writers,
                                  const std::string& wait_readers, double timeout_s) {
  const auto want = parse_wait_readers(wait_readers);
  for (const auto& [t, w] : writers) {
    const int n = readers_wanted(want, t);
    if (n > 0 && !w->wait_readers(static_cast<std::uint32_t>(n), seconds(timeout_s)))
      throw std::runtime_error("play: no " + std::to_string(n) + " reader(s) on '" + t + "' within " +
                               std::to_string(timeout_s) + " s");
  }
}

}  // namespace aben::inspect::detail
