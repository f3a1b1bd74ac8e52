// record --mcap and play of MCAP files (inspect.hpp; docs/components.md, "Recording to MCAP").
#include <algorithm>
#include <optional>
#include <thread>

#include "aben/mcap/reader.hpp"
#include "aben/mcap/writer.hpp"
#include "component/status.hpp"
#include "inspect/inspect.hpp"
#include "inspect/mcap_schemas.hpp"
#include "inspect/topic_types.hpp"

namespace aben::inspect {
namespace {

using namespace detail;
using Clock = std::chrono::steady_clock;

// The ROS face (rt/...) is recorded under its ROS names, on the default partition.
bool on_ros_face(const dds::TopicInfo& row) { return dds::is_ros_face(row); }
std::string channel_topic_of(const dds::TopicInfo& row) { return dds::ros_name(row); }

struct ChannelSchema {
  std::string name, encoding, text;
};
ChannelSchema schema_of(const dds::TopicInfo& row) {
  if (on_ros_face(row)) {
    const std::string type = ros_type_of(row.type);
    return {type, "ros2msg", ros2msg_schema(type)};
  }
  return {std::string(row.type), "omgidl", omgidl_schema(row.type)};
}

}  // namespace

bool is_mcap_file(const std::filesystem::path& file) {
  return mcap::has_mcap_magic(file) || file.extension() == ".mcap";
}

std::size_t record_mcap(const InspectOptions& o, const std::filesystem::path& file, const RecordOptions& r) {
  std::vector<const dds::TopicInfo*> rows;
  if (r.topics.empty())
    rows = every_topic();
  else
    for (const auto& t : r.topics) rows.push_back(&require_any_topic(t));

  Participants parts(o);
  dds::ShutdownSignal stop(parts.native());
  mcap::Writer writer(file, mcap::WriterOptions{"ros2", "aben-inspect", 1u << 20});
  struct Recording {
    std::unique_ptr<dds::SerializedReader> reader;
    std::uint16_t channel = 0;
    std::uint32_t sequence = 0;
  };
  std::vector<Recording> recordings;
  std::map<std::string, std::uint16_t> schema_ids;  // one Schema record per type
  dds::WaitSet ws;  // of the library: it holds the conditions of both participants
  for (const auto* row : rows) {
    const ChannelSchema schema = schema_of(*row);
    auto [it, fresh] = schema_ids.try_emplace(schema.name, 0);
    if (fresh) it->second = writer.add_schema(schema.name, schema.encoding, schema.text);
    std::map<std::string, std::string> metadata{
        {"offered_qos_profiles", offered_qos_profiles(dds::writer_qos(*row))}};
    if (!on_ros_face(*row)) metadata["partition"] = o.partition;
    Recording rec;
    rec.channel = writer.add_channel(it->second, channel_topic_of(*row), "cdr", metadata);
    // Every sample, never throttling the writers: native topics as an observer reads them; the
    // ROS face (keep-last 10 writers) with keep-all, so a slow disk loses nothing.
    const dds::Qos qos = on_ros_face(*row) ? dds::qos_reliable_keep_all(dds::kDefaultMaxBlockingTime)
                                           : dds::reader_qos(*row, dds::ReaderRole::kObserver);
    rec.reader =
        std::make_unique<dds::SerializedReader>(parts.of(*row), descriptor_of(std::string(row->name)),
                                                std::string(row->name), qos, partitions_for(o, *row));
    ws.attach(rec.reader->data_condition(), static_cast<dds_attach_t>(recordings.size() + 1));
    recordings.push_back(std::move(rec));
  }
  ws.attach(stop.condition(), 0);
  log::info("recording ", rows.size(), " topic(s) (native on domain ", o.domain, " partition '", o.partition,
            "', the ROS face on domain ", o.ros_domain, ") to MCAP ", file.string());

  const auto end = r.duration_s > 0 ? Clock::now() + seconds(r.duration_s) : Clock::time_point::max();
  std::size_t n = 0;
  auto full = [&] { return r.count != 0 && n >= r.count; };
  while (!stop.requested() && Clock::now() < end && !full()) {
    ws.wait(std::chrono::milliseconds(200));
    for (auto& rec : recordings)
      for (auto got = rec.reader->take(); !got.empty() && !full(); got = rec.reader->take())
        for (const auto& s : got) {
          const auto log_time = static_cast<std::uint64_t>(component::now_ns());
          const auto publish_time =
              s.source_time_ns > 0 ? static_cast<std::uint64_t>(s.source_time_ns) : log_time;
          writer.write(rec.channel, ++rec.sequence, log_time, publish_time, s.cdr);
          if (++n, full()) break;
        }
  }
  writer.finish();
  log::info("recorded ", n, " message(s)");
  return n;
}

std::size_t play_mcap(const InspectOptions& o, const std::filesystem::path& file, const PlayOptions& p) {
  mcap::Reader reader(file);
  Participants parts(o);
  dds::ShutdownSignal stop(parts.native());
  std::map<std::string, std::unique_ptr<AnyWriter>> writers;  // by DDS topic name
  std::map<std::uint16_t, AnyWriter*> writer_of;              // by channel id
  for (const auto& [id, channel] : reader.channels()) {
    const dds::TopicInfo* row = find_any_topic(channel.topic);
    const mcap::Schema* schema = reader.schema_of(channel);
    if (!row) {
      log::warn(file.string(), ": channel ", id, " '", channel.topic, "' is not an aben topic; skipped");
      continue;
    }
    const std::string want = schema_of(*row).name;
    if (channel.message_encoding != "cdr" || !schema || schema->name != want) {
      log::warn(file.string(), ": channel ", id, " '", channel.topic, "' holds ", channel.message_encoding,
                " of '", schema ? schema->name : "", "', not cdr of '", want, "'; skipped");
      continue;
    }
    const std::string name(row->name);
    if (!writers.count(name)) writers[name] = make_writer(parts.of(*row), name, partitions_for(o, *row));
    writer_of[id] = writers[name].get();
  }
  wait_for_play_readers(writers, p.wait_readers, p.wait_timeout_s);

  const auto start = Clock::now();
  std::optional<std::uint64_t> t0;
  std::size_t n = 0, seen = 0;
  reader.for_each_message([&](const mcap::MessageView& m) {
    if (stop.requested()) return false;
    ++seen;
    const auto w = writer_of.find(m.channel.id);
    if (w == writer_of.end()) return true;
    if (!t0) t0 = m.log_time;
    if (p.speed > 0 && m.log_time > *t0)
      std::this_thread::sleep_until(start + std::chrono::duration_cast<Clock::duration>(
                                                std::chrono::nanoseconds(m.log_time - *t0) / p.speed));
    try {
      w->second->write_cdr(m.data);
      ++n;
    } catch (const std::invalid_argument& e) {
      log::warn(file.string(), ": message ", seen, " (log_time ", m.log_time, ") on '", m.channel.topic,
                "' skipped: ", e.what());
    }
    return true;
  });
  for (auto& [t, w] : writers) (void)w->wait_acks(seconds(p.wait_timeout_s));
  log::info("played ", n, " of ", seen, " message(s) from ", file.string());
  return n;
}

}  // namespace aben::inspect
