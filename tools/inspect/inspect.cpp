#include "inspect/inspect.hpp"

#include <algorithm>
#include <cstring>
#include <deque>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <thread>
#include <type_traits>

#include "aben/dds/dds.hpp"
#include "aben/util/log.hpp"
#include "component/msg_json.hpp"
#include "component/node.hpp"
#include "component/status.hpp"
#include "inspect/topic_types.hpp"

namespace aben::inspect {
namespace {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;
using component::JsonDetail;

std::string guid_hex(const dds_guid_t& g) {
  static const char* d = "0123456789abcdef";
  std::string s;
  for (unsigned char b : g.v) {
    s += d[b >> 4];
    s += d[b & 15];
  }
  return s;
}

std::string qos_text(const dds_qos_t* q) {
  std::string s;
  dds_reliability_kind_t rk;
  dds_duration_t blocking;
  s += dds_qget_reliability(q, &rk, &blocking) && rk == DDS_RELIABILITY_RELIABLE ? "reliable" : "best_effort";
  dds_durability_kind_t dk;
  if (dds_qget_durability(q, &dk))
    s += dk == DDS_DURABILITY_TRANSIENT_LOCAL ? " transient_local"
         : dk == DDS_DURABILITY_VOLATILE      ? " volatile"
                                              : " durable";
  dds_history_kind_t hk;
  int32_t depth = 1;
  if (dds_qget_history(q, &hk, &depth))
    s += hk == DDS_HISTORY_KEEP_ALL ? " keep_all" : " keep_last(" + std::to_string(depth) + ")";
  int32_t ms, mi, mspi;
  if (dds_qget_resource_limits(q, &ms, &mi, &mspi) && ms != DDS_LENGTH_UNLIMITED)
    s += " max_samples(" + std::to_string(ms) + ")";
  return s;
}

std::vector<std::string> partitions_of(const dds_qos_t* q) {
  std::vector<std::string> out;
  uint32_t n = 0;
  char** ps = nullptr;
  if (dds_qget_partition(q, &n, &ps)) {
    for (uint32_t i = 0; i < n; ++i) {
      out.emplace_back(ps[i]);
      dds_free(ps[i]);
    }
    dds_free(ps);
  }
  if (out.empty()) out.emplace_back("");
  return out;
}

std::string prop(const dds_qos_t* q, const char* name) {
  char* v = nullptr;
  if (!dds_qget_prop(q, name, &v) || !v) return {};
  std::string s(v);
  dds_free(v);
  return s;
}

// Reads every sample of a built-in reader (read, so repeated calls see them again).
template <typename S, typename F>
void read_all(dds_entity_t reader, F&& f) {
  constexpr int kMax = 256;
  void* buf[kMax] = {nullptr};
  dds_sample_info_t info[kMax];
  const dds_return_t n = dds::check(dds_read(reader, buf, info, kMax, kMax), "dds_read (built-in topic)");
  for (dds_return_t i = 0; i < n; ++i)
    if (info[i].valid_data && info[i].instance_state == DDS_ALIVE_INSTANCE_STATE)
      f(*static_cast<const S*>(buf[i]));
  if (n > 0) (void)dds_return_loan(reader, buf, n);
}

using namespace detail;

}  // namespace

json TopicInfo::to_json() const {
  return json{{"topic", name},      {"dds_topic", dds_name}, {"type", type}, {"writers", writers},
              {"readers", readers}, {"hosts", hosts},        {"qos", qos},   {"partitions", partitions}};
}

const std::vector<std::string>& aben_topics() {
  static const std::vector<std::string> v = [] {
    std::vector<std::string> names;
    for (const auto& row : dds::topics::kAll) names.emplace_back(row.name);
    return names;
  }();
  return v;
}

void require_aben_topic(const std::string& name) {
  const auto& v = aben_topics();
  if (std::find(v.begin(), v.end(), name) != v.end()) return;
  std::string known;
  for (const auto& t : v) known += (known.empty() ? "" : ", ") + t;
  throw std::invalid_argument("unknown topic '" + name + "' (aben topics: " + known + ")");
}

namespace {

// The built-in topic readers of one domain, for list.
struct Discovery {
  explicit Discovery(int domain)
      : part(domain_of(domain)),
        pubs(dds::check(dds_create_reader(part.handle(), DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr),
                        "dds_create_reader DCPSPublication")),
        subs(
            dds::check(dds_create_reader(part.handle(), DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, nullptr, nullptr),
                       "dds_create_reader DCPSSubscription")),
        pps(dds::check(dds_create_reader(part.handle(), DDS_BUILTIN_TOPIC_DCPSPARTICIPANT, nullptr, nullptr),
                       "dds_create_reader DCPSParticipant")) {}

  // Adds what was discovered to `topics` (by shown name: the ROS face by its ROS name).
  void collect(std::map<std::string, TopicInfo>& topics) {
    dds_guid_t self;
    dds::check(dds_get_guid(part.handle(), &self), "dds_get_guid");
    std::map<std::string, std::string> hosts;  // participant guid -> "host (process pid)"
    read_all<dds_builtintopic_participant_t>(pps.handle(), [&](const dds_builtintopic_participant_t& s) {
      std::string h = prop(s.qos, "__Hostname");
      const std::string proc = prop(s.qos, "__ProcessName"), pid = prop(s.qos, "__Pid");
      if (h.empty()) h = "?";
      if (!proc.empty()) h += " (" + proc + (pid.empty() ? "" : " " + pid) + ")";
      hosts[guid_hex(s.key)] = h;
    });
    const std::string me = guid_hex(self);
    auto add = [&](const dds_builtintopic_endpoint_t& e, bool writer) {
      if (!e.topic_name || guid_hex(e.participant_key) == me) return;
      const dds::TopicInfo* row = dds::find_topic(e.topic_name);
      const std::string shown = row ? dds::ros_name(*row) : std::string(e.topic_name);
      TopicInfo& t = topics[shown];
      t.name = shown;
      t.dds_name = e.topic_name;
      t.type = e.type_name ? e.type_name : "";
      (writer ? t.writers : t.readers)++;
      const auto h = hosts.find(guid_hex(e.participant_key));
      t.hosts.insert(h == hosts.end() ? "?" : h->second);
      t.qos.insert((writer ? "W: " : "R: ") + qos_text(e.qos));
      for (auto& p : partitions_of(e.qos)) t.partitions.insert(p);
    };
    read_all<dds_builtintopic_endpoint_t>(pubs.handle(),
                                          [&](const dds_builtintopic_endpoint_t& e) { add(e, true); });
    read_all<dds_builtintopic_endpoint_t>(subs.handle(),
                                          [&](const dds_builtintopic_endpoint_t& e) { add(e, false); });
  }

  dds::Participant part;
  dds::Entity pubs, subs, pps;
};

}  // namespace

int resolve_ros_domain(int domain, bool domain_given, std::optional<int> ros_domain, const char* env) {
  if (ros_domain) return *ros_domain;
  if (domain_given || !env || !*env) return domain;
  try {
    std::size_t used = 0;
    const int d = std::stoi(env, &used);
    if (used == std::strlen(env)) return d;
  } catch (const std::exception&) {
  }
  throw std::invalid_argument(std::string("ROS_DOMAIN_ID='") + env + "' is not a domain id");
}

std::vector<TopicInfo> list_topics(const InspectOptions& o, std::chrono::milliseconds wait) {
  std::vector<std::unique_ptr<Discovery>> domains;  // the native domain, and the ROS face's if it differs
  domains.push_back(std::make_unique<Discovery>(o.domain));
  if (o.ros_domain != o.domain) domains.push_back(std::make_unique<Discovery>(o.ros_domain));
  std::this_thread::sleep_for(wait);  // discovery is asynchronous: give it time
  std::map<std::string, TopicInfo> topics;
  for (auto& d : domains) d->collect(topics);
  std::vector<TopicInfo> out;
  for (auto& [n, t] : topics) out.push_back(std::move(t));
  return out;
}

void print_topics(std::ostream& out, const std::vector<TopicInfo>& topics) {
  if (topics.empty()) {
    out << "no topics discovered (other domain? CYCLONEDDS_URI?)\n";
    return;
  }
  for (const auto& t : topics) {
    out << t.name << "  [" << t.type << "]  writers " << t.writers << "  readers " << t.readers
        << (t.dds_name != t.name ? "  (DDS topic " + t.dds_name + ")" : "") << "\n";
    std::string hs;
    for (const auto& h : t.hosts) hs += (hs.empty() ? "" : ", ") + h;
    out << "    hosts: " << hs << "\n";
    std::string ps;
    for (const auto& p : t.partitions)
      ps += (ps.empty() ? "" : ", ") + (p.empty() ? std::string("(default)") : p);
    out << "    partitions: " << ps << "\n";
    for (const auto& q : t.qos) out << "    qos " << q << "\n";
  }
}

std::size_t echo(const InspectOptions& o, const std::string& topic, const EchoOptions& e, std::ostream& out) {
  const dds::TopicInfo& row = require_any_topic(topic);  // native, ROS or rt/ name
  dds::Participant part(domain_for(o, row));
  dds::ShutdownSignal stop(part);
  auto reader = make_reader(part, std::string(row.name), partitions_for(o, row), false);
  dds::WaitSet ws(part);
  ws.attach(reader->condition(), 1);
  ws.attach(stop.condition(), 2);
  const auto deadline = e.timeout_s > 0 ? Clock::now() + seconds(e.timeout_s) : Clock::time_point::max();
  std::size_t n = 0;
  while (!stop.requested() && (e.count == 0 || n < e.count) && Clock::now() < deadline) {
    ws.wait(std::min<std::chrono::nanoseconds>(
        std::chrono::milliseconds(500),
        deadline == Clock::time_point::max()
            ? std::chrono::nanoseconds(std::chrono::milliseconds(500))
            : std::chrono::duration_cast<std::chrono::nanoseconds>(deadline - Clock::now())));
    for (auto& j : reader->take_json(e.full ? JsonDetail::kFull : JsonDetail::kSummary, nullptr)) {
      out << j.dump() << "\n" << std::flush;
      if (e.count && ++n >= e.count) break;
      if (!e.count) ++n;
    }
  }
  return n;
}

HzStats hz(const InspectOptions& o, const std::string& topic, const HzOptions& h, std::ostream& out) {
  const dds::TopicInfo& row = require_any_topic(topic);
  dds::Participant part(domain_for(o, row));
  dds::ShutdownSignal stop(part);
  HzStats total;
  std::deque<Clock::time_point> arrivals;
  double lat_sum = 0;
  std::size_t lat_n = 0;
  double period_lat_sum = 0, period_lat_max = 0;
  std::size_t period_n = 0;
  const auto start = Clock::now();
  const auto end = h.duration_s > 0 ? start + seconds(h.duration_s) : Clock::time_point::max();
  auto next_print = start + seconds(h.period_s);
  with_type(std::string(row.name), [&](auto tag) {
    using T = typename decltype(tag)::type;
    dds::Topic<T> t(part, row.name);
    dds::Reader<T> reader(part, t, reader_qos_of<T>(false), partitions_for(o, row));
    dds::WaitSet ws(part);
    ws.attach(reader.data_condition(), 1);
    ws.attach(stop.condition(), 2);
    while (!stop.requested() && Clock::now() < end) {
      ws.wait(std::max(std::chrono::duration_cast<std::chrono::nanoseconds>(next_print - Clock::now()),
                       std::chrono::nanoseconds(1000000)));
      for (;;) {
        auto got = reader.take();
        if (got.samples.empty()) break;
        const auto now = Clock::now();
        const auto now_ns = component::now_ns();
        for (const auto& s : got.samples) {
          arrivals.push_back(now);
          if (arrivals.size() > h.window) arrivals.pop_front();
          ++total.samples;
          ++period_n;
          const std::int64_t ts = stamp_of(s);
          if (ts > 0) {
            const double ms = static_cast<double>(now_ns - ts) / 1e6;
            lat_sum += ms;
            ++lat_n;
            period_lat_sum += ms;
            period_lat_max = std::max(period_lat_max, ms);
            total.latency_max_ms = std::max(total.latency_max_ms, ms);
          }
        }
      }
      if (Clock::now() >= next_print) {
        double rate = 0;
        if (arrivals.size() >= 2)
          rate = static_cast<double>(arrivals.size() - 1) /
                 std::chrono::duration<double>(arrivals.back() - arrivals.front()).count();
        total.rate_hz = rate;
        out << std::fixed << std::setprecision(2) << topic << ": rate " << rate << " Hz  latency mean "
            << (period_n ? period_lat_sum / static_cast<double>(period_n) : 0.0) << " ms max "
            << period_lat_max << " ms  (" << period_n << " new, " << total.samples << " total)\n"
            << std::flush;
        period_n = 0;
        period_lat_sum = period_lat_max = 0;
        next_print += seconds(h.period_s);
      }
    }
    return 0;
  });
  total.latency_mean_ms = lat_n ? lat_sum / static_cast<double>(lat_n) : 0.0;
  return total;
}

std::size_t record(const InspectOptions& o, const std::filesystem::path& file, const RecordOptions& r) {
  const auto topics = r.topics.empty() ? aben_topics() : r.topics;
  for (const auto& t : topics) {
    if (const auto* row = find_any_topic(t); row && dds::is_ros_face(*row))
      throw std::invalid_argument("'" + t +
                                  "' is on the ROS face: JSON Lines hold the native topics; record --mcap");
    require_aben_topic(t);
  }
  std::ofstream outf(file);
  if (!outf) throw std::runtime_error(file.string() + ": cannot open for writing (record)");
  dds::Participant part(domain_of(o.domain));
  dds::ShutdownSignal stop(part);
  std::vector<std::unique_ptr<AnyReader>> readers;
  dds::WaitSet ws(part);
  for (const auto& t : topics) {
    readers.push_back(make_reader(part, t, parts_of(o.partition), true));
    ws.attach(readers.back()->condition(), static_cast<dds_attach_t>(readers.size()));
  }
  ws.attach(stop.condition(), 0);
  const auto end = r.duration_s > 0 ? Clock::now() + seconds(r.duration_s) : Clock::time_point::max();
  std::size_t n = 0;
  log::info("recording ", topics.size(), " topic(s) on partition '", o.partition, "' to ", file.string());
  while (!stop.requested() && Clock::now() < end && (r.count == 0 || n < r.count)) {
    ws.wait(std::chrono::milliseconds(200));
    for (auto& rd : readers)
      for (auto& j : rd->take_json(JsonDetail::kFull, nullptr)) {
        outf << json{{"topic", rd->topic()}, {"t_ns", component::now_ns()}, {"sample", std::move(j)}}.dump()
             << "\n";
        ++n;
      }
  }
  outf.flush();
  if (!outf) throw std::runtime_error(file.string() + ": write failed (record)");
  log::info("recorded ", n, " sample(s)");
  return n;
}

std::size_t play(const InspectOptions& o, const std::filesystem::path& file, const PlayOptions& p) {
  if (is_mcap_file(file)) return play_mcap(o, file, p);
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file.string() + ": cannot open (play)");
  struct Line {
    std::string topic;
    std::int64_t t_ns;
    json sample;
  };
  std::vector<Line> lines;
  std::string text;
  int no = 0;
  while (std::getline(in, text)) {
    ++no;
    if (text.empty()) continue;
    try {
      json j = json::parse(text);
      Line l{j.at("topic").get<std::string>(), j.at("t_ns").get<std::int64_t>(), std::move(j.at("sample"))};
      require_aben_topic(l.topic);
      lines.push_back(std::move(l));
    } catch (const std::exception& e) {
      throw std::runtime_error(file.string() + ":" + std::to_string(no) + ": " + e.what());
    }
  }
  dds::Participant part(domain_of(o.domain));
  dds::ShutdownSignal stop(part);
  std::map<std::string, std::unique_ptr<AnyWriter>> writers;
  for (const auto& l : lines)
    if (!writers.count(l.topic)) writers[l.topic] = make_writer(part, l.topic, parts_of(o.partition));
  wait_for_play_readers(writers, p.wait_readers, p.wait_timeout_s);
  const auto start = Clock::now();
  const std::int64_t t0 = lines.empty() ? 0 : lines.front().t_ns;
  std::size_t n = 0;
  for (std::size_t i = 0; i < lines.size() && !stop.requested(); ++i) {
    if (p.speed > 0)
      std::this_thread::sleep_until(start + std::chrono::duration_cast<Clock::duration>(
                                                std::chrono::nanoseconds(lines[i].t_ns - t0) / p.speed));
    try {
      writers.at(lines[i].topic)->write(lines[i].sample);
      ++n;
    } catch (const std::invalid_argument& e) {
      log::warn(file.string(), ": sample ", i + 1, " on '", lines[i].topic, "' skipped: ", e.what());
    }
  }
  for (auto& [t, w] : writers) (void)w->wait_acks(seconds(p.wait_timeout_s));
  log::info("played ", n, " of ", lines.size(), " sample(s)");
  return n;
}

}  // namespace aben::inspect
