#include "demo.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "aben/dds/dds.hpp"
#include "aben/util/log.hpp"
#include "aben/util/progress.hpp"

namespace aben::demo {
namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

dds_domainid_t domain_of(int domain) {
  return domain < 0 ? DDS_DOMAIN_DEFAULT : static_cast<dds_domainid_t>(domain);
}

std::vector<std::string> partitions_of(const std::string& p) {
  return p.empty() ? std::vector<std::string>{} : std::vector<std::string>{p};
}

// A colour from the sample number (RGB order), bright enough to see.
cv::Scalar palette(std::uint64_t seq, int salt) {
  const std::uint64_t h =
      (seq + 1) * 0x9E3779B97F4A7C15ULL + static_cast<std::uint64_t>(salt) * 0xBF58476D1CE4E5B9ULL;
  return cv::Scalar(64 + (h >> 8) % 192, 64 + (h >> 24) % 192, 64 + (h >> 40) % 192);
}

}  // namespace

cv::Mat synthesize_scene(std::uint64_t seq, int width, int height, Box* target, Box* source) {
  if (width < 64 || height < 48)
    throw std::invalid_argument("synthesize_scene: image " + std::to_string(width) + "x" +
                                std::to_string(height) + " is smaller than 64x48");
  cv::Mat img(height, width, CV_8UC3);
  // Wall: vertical gradient between two colours of this sample; floor below 2/3.
  const cv::Scalar top = palette(seq, 1), bottom = palette(seq, 2);
  const int floor_y = height * 2 / 3;
  for (int y = 0; y < floor_y; ++y) {
    const double t = static_cast<double>(y) / floor_y;
    img.row(y).setTo(top * (1 - t) + bottom * t);
  }
  img.rowRange(floor_y, height).setTo(cv::Scalar(110, 90, 70));
  // A wagon (source) whose place and size depend on seq, with an object (target) on it.
  const int wagon_w = width / 4 + static_cast<int>(seq % 7) * width / 40;
  const int wagon_h = height / 6;
  const int wagon_x = static_cast<int>((seq * 37) % static_cast<std::uint64_t>(width - wagon_w));
  const int wagon_y = floor_y - wagon_h / 2;
  const cv::Rect wagon(wagon_x, wagon_y, wagon_w, wagon_h);
  cv::rectangle(img, wagon, palette(seq, 3), cv::FILLED);
  cv::rectangle(img, wagon, cv::Scalar(30, 30, 30), 2);
  const int obj_w = std::max(8, wagon_w / 4), obj_h = std::max(8, height / 8);
  const cv::Rect object(wagon_x + wagon_w / 2 - obj_w / 2, wagon_y - obj_h, obj_w, obj_h);
  cv::rectangle(img, object, palette(seq, 4), cv::FILLED);
  cv::circle(img, {object.x + obj_w / 2, object.y + obj_h / 3}, std::max(2, obj_w / 5),
             cv::Scalar(250, 250, 250), cv::FILLED);
  // A few distractors and the sample number on the wall.
  for (int k = 0; k < 4; ++k) {
    const std::uint64_t h = (seq + 11) * (k + 3) * 2654435761ULL;
    cv::circle(img, {static_cast<int>(h % width), static_cast<int>((h >> 16) % floor_y)},
               6 + static_cast<int>((h >> 32) % 20), palette(seq, 10 + k), cv::FILLED);
  }
  cv::putText(img, "aben demo #" + std::to_string(seq), {width / 20, height / 8}, cv::FONT_HERSHEY_SIMPLEX,
              height / 480.0 * 1.2, cv::Scalar(255, 255, 255), 2);
  if (target) *target = Box{float(object.x), float(object.y), float(object.width), float(object.height)};
  if (source) *source = Box{float(wagon.x), float(wagon.y), float(wagon.width), float(wagon.height)};
  return img;
}

msg::FetchQuery make_demo_query(const std::string& run_id, std::uint64_t seq, int width, int height) {
  msg::FetchQuery q;
  q.request_id = run_id + "/" + std::to_string(seq);
  q.run_id = run_id;
  q.seq = seq;
  q.sample_id = "demo_" + std::to_string(seq);
  q.image = synthesize_scene(seq, width, height, &q.target, &q.source);
  q.encoding = msg::PixelEncoding::kRgb8;
  q.references = {"bring me the object on the wagon"};
  q.capture_time_ns = now_ns();
  return q;
}

std::uint64_t image_checksum(const cv::Mat& image) {
  // FNV-1a over 64-bit little-endian words (then the tail bytes) of each row: a strong
  // enough corruption check at memory speed.
  std::uint64_t h = 1469598103934665603ULL;
  const std::size_t row = static_cast<std::size_t>(image.cols) * image.elemSize();
  for (int y = 0; y < image.rows; ++y) {
    const unsigned char* p = image.ptr(y);
    std::size_t i = 0;
    for (; i + 8 <= row; i += 8) {
      std::uint64_t w;
      std::memcpy(&w, p + i, 8);
      h = (h ^ w) * 1099511628211ULL;
    }
    for (; i < row; ++i) h = (h ^ p[i]) * 1099511628211ULL;
  }
  return h;
}

Malformed parse_malformed(const std::string& name) {
  if (name == "length") return Malformed::kByteLength;
  if (name == "box") return Malformed::kBoxOutside;
  if (name == "nan") return Malformed::kNaNBox;
  throw std::invalid_argument("unknown malformed kind '" + name + "' (expected length, box or nan)");
}

PublisherSummary run_publisher(const PublisherConfig& c) {
  dds::Participant participant(domain_of(c.domain));
  std::optional<dds::ShutdownSignal> shutdown;
  if (c.handle_signals) shutdown.emplace(participant);
  const auto parts = partitions_of(c.partition);
  dds::Topic<msg::FetchQuery> query_topic(participant);
  dds::Topic<msg::RunControl> control_topic(participant);
  dds::Writer<msg::FetchQuery> queries(
      participant, query_topic, dds::writer_qos(dds::topics::kFetchQuery, dds::kDefaultMaxBlockingTime),
      parts);
  dds::Writer<msg::RunControl> control(participant, control_topic, dds::writer_qos(dds::topics::kRunControl),
                                       parts);
  PublisherSummary s;
  auto stop = [&] { return shutdown && shutdown->requested(); };

  const auto wait =
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(c.wait_seconds));
  if (c.wait_readers > 0) {
    log::info("waiting for ", c.wait_readers, " reader(s) on '", query_topic.name(), "' partition '",
              c.partition, "'");
    if (!queries.wait_for_readers(c.wait_readers, wait) || !control.wait_for_readers(c.wait_readers, wait))
      throw std::runtime_error("no " + std::to_string(c.wait_readers) + " reader(s) matched within " +
                               std::to_string(c.wait_seconds) + " s (partition '" + c.partition + "')");
  }
  msg::RunControl rc;
  rc.run_id = c.run_id;
  rc.kind = msg::RunControlKind::kStart;
  rc.query_count = static_cast<std::uint32_t>(c.count);
  rc.description = "aben-demo-pub";
  rc.time_ns = now_ns();
  control.write(rc);

  std::unique_ptr<ProgressBar> bar;
  if (c.progress) bar = std::make_unique<ProgressBar>("publish", static_cast<std::int64_t>(c.count));
  const auto start = Clock::now();
  const auto period =
      c.rate_hz > 0 ? std::chrono::duration<double>(1.0 / c.rate_hz) : std::chrono::duration<double>(0);
  for (std::uint64_t seq = 0; seq < c.count && !stop(); ++seq) {
    if (c.rate_hz > 0)
      std::this_thread::sleep_until(
          start + std::chrono::duration_cast<Clock::duration>(period * static_cast<double>(seq)));
    const auto q = make_demo_query(c.run_id, seq, c.width, c.height);
    s.readers = std::max(s.readers, queries.matched_readers());  // before the write: the reader needs it
    if (c.unregister)
      queries.write_and_unregister(q);
    else
      queries.write(q);
    ++s.sent;
    s.bytes += q.image.total() * q.image.elemSize();
    if (seq == 0) {
      for (Malformed m : c.malformed) {  // raw samples the receiver must reject
        auto raw =
            dds::to_msg(make_demo_query(c.run_id + "-bad", 1000000 + s.malformed_sent, c.width, c.height));
        if (m == Malformed::kByteLength) {
          std::vector<unsigned char> bytes(static_cast<std::size_t>(c.width) * c.height * 3 - 3, 0);
          dds::set_bytes(raw->image.data, bytes.data(), bytes.size());
        } else if (m == Malformed::kBoxOutside) {
          raw->target.x = static_cast<float>(c.width);  // starts at the right edge: leaves the image
        } else {
          raw->source.w = std::numeric_limits<float>::quiet_NaN();
        }
        queries.write_raw(*raw);
        ++s.malformed_sent;
      }
    }
    if (bar) bar->advance(1);
  }
  if (bar) bar->finish();
  s.interrupted = stop();
  rc.kind = msg::RunControlKind::kEnd;
  rc.query_count = static_cast<std::uint32_t>(s.sent);
  rc.time_ns = now_ns();
  control.write(rc);
  s.acked = queries.wait_for_acks(wait) && control.wait_for_acks(wait);
  s.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return s;
}

SubscriberSummary run_subscriber(const SubscriberConfig& c) {
  dds::Participant participant(domain_of(c.domain));
  std::optional<dds::ShutdownSignal> shutdown;
  if (c.handle_signals) shutdown.emplace(participant);
  const auto parts = partitions_of(c.partition);
  dds::Topic<msg::FetchQuery> query_topic(participant);
  dds::Topic<msg::RunControl> control_topic(participant);
  // The demo measures the bound itself: unbounded by default, --max-samples N to set one.
  dds::Qos query_qos = dds::reader_qos(dds::topics::kFetchQuery, dds::ReaderRole::kObserver);
  if (c.max_samples > 0) query_qos.resource_limits({c.max_samples});
  dds::Reader<msg::FetchQuery> queries(participant, query_topic, query_qos, parts);
  dds::Reader<msg::RunControl> control(participant, control_topic, dds::reader_qos(dds::topics::kRunControl),
                                       parts);
  enum : dds_attach_t { kQueries = 1, kControl = 2, kShutdown = 3 };
  dds::WaitSet ws(participant);
  ws.attach(queries.data_condition(), kQueries);
  ws.attach(control.data_condition(), kControl);
  if (shutdown) ws.attach(shutdown->condition(), kShutdown);
  log::info("listening on '", query_topic.name(), "' partition '", c.partition, "' domain ",
            participant.domain());

  SubscriberSummary s;
  s.expected = c.count;
  std::optional<std::uint64_t> last_seq;
  Clock::time_point first{}, last{};
  auto last_traffic = Clock::now();
  const auto idle =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(c.idle_seconds));
  auto done = [&] {
    if (c.count > 0) return s.received >= c.count;
    return s.end_of_run && s.received >= s.end_of_run_count;
  };
  while (!done()) {
    auto timeout =
        c.idle_seconds > 0
            ? std::chrono::duration_cast<std::chrono::nanoseconds>(last_traffic + idle - Clock::now())
            : std::chrono::nanoseconds(DDS_INFINITY);
    if (timeout <= std::chrono::nanoseconds(0)) {
      log::warn("no traffic for ", c.idle_seconds, " s: stopping");
      break;
    }
    ws.wait(timeout);
    if (shutdown && shutdown->requested()) {
      s.interrupted = true;
      log::info("stopping on signal ", shutdown->signal_number());
      break;
    }
    for (auto& rc : control.take().samples) {
      last_traffic = Clock::now();
      if (rc.kind == msg::RunControlKind::kEnd) {
        s.end_of_run = true;
        s.end_of_run_count = rc.query_count;
        if (c.count == 0) s.expected = rc.query_count;
        log::info("end of run '", rc.run_id, "': ", rc.query_count, " queries");
      }
    }
    for (;;) {
      auto got = queries.take();
      if (got.samples.empty() && got.rejected.empty()) break;
      last_traffic = Clock::now();
      for (const auto& reason : got.rejected) {
        ++s.rejected;
        log::warn(reason);
      }
      for (const auto& q : got.samples) {
        const auto now = Clock::now();
        if (s.received == 0) first = now;
        last = now;
        ++s.received;
        s.bytes += q.image.total() * q.image.elemSize();
        if ((!last_seq && q.seq == 0) || (last_seq && q.seq == *last_seq + 1))
          ++s.in_order;
        else
          log::warn("out of order: seq ", q.seq, " after ", last_seq ? std::to_string(*last_seq) : "none");
        last_seq = q.seq;
        if (c.verify) {
          const cv::Mat expected = synthesize_scene(q.seq, q.image.cols, q.image.rows);
          if (image_checksum(expected) != image_checksum(q.image)) {
            ++s.corrupt;
            log::warn("request '", q.request_id, "': image checksum differs from the regenerated scene");
          }
        }
      }
    }
  }
  s.seconds = std::chrono::duration<double>(last - first).count();
  return s;
}

std::string format_summary(const SubscriberSummary& s) {
  std::ostringstream o;
  const double mb = static_cast<double>(s.bytes) / 1e6;
  o << "received=" << s.received << " expected=" << s.expected << " in_order=" << s.in_order
    << " corrupt=" << s.corrupt << " rejected=" << s.rejected << " bytes=" << s.bytes
    << " end_of_run=" << (s.end_of_run ? 1 : 0) << " interrupted=" << (s.interrupted ? 1 : 0);
  char buf[96];
  std::snprintf(buf, sizeof buf, " seconds=%.3f rate_hz=%.1f mb_per_s=%.1f", s.seconds,
                s.seconds > 0 ? static_cast<double>(s.received - 1) / s.seconds : 0.0,
                s.seconds > 0 ? mb / s.seconds : 0.0);
  o << buf << " ok=" << (s.ok() ? 1 : 0);
  return o.str();
}

std::string format_summary(const PublisherSummary& s) {
  std::ostringstream o;
  char buf[96];
  std::snprintf(buf, sizeof buf, " seconds=%.3f rate_hz=%.1f mb_per_s=%.1f", s.seconds,
                s.seconds > 0 ? static_cast<double>(s.sent) / s.seconds : 0.0,
                s.seconds > 0 ? static_cast<double>(s.bytes) / 1e6 / s.seconds : 0.0);
  o << "sent=" << s.sent << " malformed_sent=" << s.malformed_sent << " bytes=" << s.bytes << buf
    << " readers=" << s.readers << " acked=" << (s.acked ? 1 : 0)
    << " interrupted=" << (s.interrupted ? 1 : 0);
  return o.str();
}

}  // namespace aben::demo
