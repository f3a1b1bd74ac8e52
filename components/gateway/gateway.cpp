#include "gateway/gateway.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <map>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>

#include "aben/dds/dds.hpp"
#include "aben/util/log.hpp"
#include "aben/util/rate_limit.hpp"
#include "component/in_flight.hpp"
#include "component/node.hpp"
#include "component/status.hpp"

namespace aben::gateway {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::duration_cast;
using std::chrono::nanoseconds;

[[noreturn]] void fail(const std::string& field, const std::string& what) {
  throw std::invalid_argument(field + ": " + what);
}

// Largest image side served (guards the size arithmetic).
constexpr std::uint32_t kMaxSide = 1u << 15;
// Native components whose heartbeat has not come for this long leave the diagnostics.
constexpr std::int64_t kForgetAfterNs = 600'000'000'000;
constexpr std::size_t kMaxRelayed = 256;

struct Layout {
  int channels;
  int to_native;  // cv::cvtColor code to the native 3-channel image, -1: copy as is
  msg::PixelEncoding native;
};

Layout layout_of(const std::string& encoding) {
  if (encoding == "rgb8") return {3, -1, msg::PixelEncoding::kRgb8};
  if (encoding == "bgr8") return {3, -1, msg::PixelEncoding::kBgr8};
  if (encoding == "rgba8") return {4, cv::COLOR_RGBA2RGB, msg::PixelEncoding::kRgb8};
  if (encoding == "bgra8") return {4, cv::COLOR_BGRA2BGR, msg::PixelEncoding::kBgr8};
  if (encoding == "mono8") return {1, cv::COLOR_GRAY2RGB, msg::PixelEncoding::kRgb8};
  fail("FetchQuery.image.encoding",
       "'" + log::clip(encoding) + "' is not served (rgb8, bgr8, rgba8, bgra8, mono8)");
}

Box to_box(const msg::ros::RegionOfInterest& r, const msg::ros::Image& im, const std::string& field) {
  if (r.width == 0 || r.height == 0)
    fail(field, "empty region " + std::to_string(r.width) + "x" + std::to_string(r.height));
  if (std::uint64_t{r.x_offset} + r.width > im.width || std::uint64_t{r.y_offset} + r.height > im.height)
    fail(field, "region x_offset=" + std::to_string(r.x_offset) + " y_offset=" + std::to_string(r.y_offset) +
                    " width=" + std::to_string(r.width) + " height=" + std::to_string(r.height) +
                    " leaves the " + std::to_string(im.width) + "x" + std::to_string(im.height) + " image");
  return Box{static_cast<float>(r.x_offset), static_cast<float>(r.y_offset), static_cast<float>(r.width),
             static_cast<float>(r.height)};
}

msg::ros::KeyValue kv(std::string key, std::string value) { return {std::move(key), std::move(value)}; }

}  // namespace

msg::FetchQuery to_native_query(const msg::ros::FetchQuery& query, const std::string& run_id,
                                std::uint64_t seq, std::int64_t time_ns) {
  const msg::ros::Image& im = query.image;
  const Layout layout = layout_of(im.encoding);
  if (im.width == 0 || im.height == 0 || im.width > kMaxSide || im.height > kMaxSide)
    fail("FetchQuery.image.width", "image size " + std::to_string(im.width) + "x" +
                                       std::to_string(im.height) + " (each side must be 1.." +
                                       std::to_string(kMaxSide) + ")");
  const std::uint64_t row_bytes = std::uint64_t{im.width} * static_cast<std::uint64_t>(layout.channels);
  if (im.step < row_bytes)
    fail("FetchQuery.image.step", std::to_string(im.step) +
                                      " bytes, less than width*channels = " + std::to_string(im.width) + "*" +
                                      std::to_string(layout.channels) + " = " + std::to_string(row_bytes));
  const std::uint64_t expected = std::uint64_t{im.step} * im.height;
  if (im.data.size() != expected)
    fail("FetchQuery.image.data", std::to_string(im.data.size()) +
                                      " bytes, expected step*height = " + std::to_string(im.step) + "*" +
                                      std::to_string(im.height) + " = " + std::to_string(expected));
  msg::FetchQuery q;
  q.run_id = run_id;
  q.seq = seq;
  q.request_id = run_id + "/" + std::to_string(seq);
  q.sample_id = query.query_id.empty() ? q.request_id : query.query_id;
  q.target = to_box(query.target, im, "FetchQuery.target");
  q.source = to_box(query.source, im, "FetchQuery.source");
  // is_bigendian does not matter: every served encoding has 8-bit channels.
  const cv::Mat rows(static_cast<int>(im.height), static_cast<int>(im.width), CV_8UC(layout.channels),
                     const_cast<std::uint8_t*>(im.data.data()), im.step);
  if (layout.to_native < 0)
    rows.copyTo(q.image);
  else
    cv::cvtColor(rows, q.image, layout.to_native);
  q.encoding = layout.native;
  q.capture_time_ns = time_ns;
  msg::validate(q);
  return q;
}

msg::ros::FetchInstruction to_ros_instruction(const msg::Instruction& instruction,
                                              const msg::ros::Header& header, const std::string& query_id) {
  msg::ros::FetchInstruction out;
  out.header = header;
  out.query_id = query_id;
  out.instruction = instruction.text;
  out.log_probability = instruction.log_prob;
  out.model_id = instruction.model_id;
  return out;
}

msg::ros::DiagnosticStatus to_diagnostic(const msg::ComponentStatus& status, std::int64_t now_ns,
                                         std::int64_t stale_after_ns) {
  using Level = msg::ros::DiagnosticLevel;
  msg::ros::DiagnosticStatus d;
  d.name = "aben/" + status.instance_id;
  d.hardware_id = status.host;
  const std::string state(msg::to_string(status.state));
  switch (status.state) {
    case msg::ComponentState::kRunning:
    case msg::ComponentState::kIdle:
      d.level = Level::kOk;
      break;
    case msg::ComponentState::kFailed:
      d.level = Level::kError;
      break;
    default:  // starting, draining, stopped
      d.level = Level::kWarn;
  }
  d.message = state;
  if (now_ns - status.status_time_ns > stale_after_ns) {
    d.level = Level::kStale;
    d.message = "no heartbeat for " + std::to_string((now_ns - status.status_time_ns) / 1'000'000'000) +
                " s (last state " + state + ")";
  }
  if (!status.last_error.empty()) d.message += "; last error: " + log::clip(status.last_error);
  d.values = {kv("kind", std::string(msg::to_string(status.kind))),
              kv("served", std::to_string(status.processed_count)),
              kv("rejected", std::to_string(status.rejected_count)),
              kv("last_reason", status.last_error),
              kv("queue_length", std::to_string(status.queue_length)),
              kv("mean_latency_ms", std::to_string(status.mean_latency_ms)),
              kv("pid", std::to_string(status.pid))};
  return d;
}

std::string describe(const GatewaySummary& s) {
  std::ostringstream o;
  o << "received=" << s.received << " served=" << s.served << " rejected=" << s.rejected
    << " unanswered=" << s.unanswered << " diagnostics=" << s.diagnostics;
  return o.str();
}

namespace {

// A query handed to the native side, waiting for its Instruction.
struct Pending {
  msg::ros::Header header;
  std::string query_id;
  Clock::time_point since;
};

class Gateway {
 public:
  explicit Gateway(const GatewayConfig& c)
      : c_(c),
        node_(msg::ComponentKind::kGateway, c.common, c.handle_signals),
        run_id_(c.run_id.empty() ? "serve-" + std::to_string(component::now_ns() / 1'000'000'000) + "-" +
                                       std::to_string(::getpid())
                                 : c.run_id),
        ros_(static_cast<dds_domainid_t>(c.ros_domain)),
        ros_query_topic_(ros_, dds::topics::kRosFetchQuery.name,
                         dds::reader_qos(dds::topics::kRosFetchQuery)),
        ros_answer_topic_(ros_, dds::topics::kRosFetchInstruction.name,
                          dds::writer_qos(dds::topics::kRosFetchInstruction)),
        ros_diagnostics_topic_(ros_, dds::topics::kRosDiagnostics.name,
                               dds::writer_qos(dds::topics::kRosDiagnostics)),
        ros_queries_(ros_, ros_query_topic_, dds::reader_qos(dds::topics::kRosFetchQuery)),
        ros_sensor_queries_(ros_, ros_query_topic_, dds::ros_sensor_data_qos()),
        ros_answers_(ros_, ros_answer_topic_, dds::writer_qos(dds::topics::kRosFetchInstruction)),
        ros_diagnostics_(ros_, ros_diagnostics_topic_, dds::writer_qos(dds::topics::kRosDiagnostics)),
        query_topic_(node_.participant()),
        instruction_topic_(node_.participant()),
        status_topic_(node_.participant()),
        queries_(node_.participant(), query_topic_, dds::writer_qos(dds::topics::kFetchQuery),
                 node_.partitions()),
        answers_(node_.participant(), instruction_topic_, dds::reader_qos(dds::topics::kInstruction),
                 node_.partitions()),
        statuses_(node_.participant(), status_topic_, dds::reader_qos(dds::topics::kComponentStatus),
                  node_.partitions()),
        window_(c.window, std::chrono::milliseconds(static_cast<std::int64_t>(c.answer_timeout_s * 1000))) {
    for (dds::WaitSet* ws : {&taking_, &full_}) {
      ws->attach(answers_.data_condition(), kAnswers);
      ws->attach(statuses_.data_condition(), kStatuses);
      node_.attach_stop(*ws, kStop);
    }
    taking_.attach(ros_queries_.data_condition(), kQueries);
    taking_.attach(ros_sensor_queries_.data_condition(), kSensorQueries);
  }

  GatewaySummary run() {
    std::cout << "run " << run_id_ << std::endl;
    log::info("ROS 2 face on domain ", c_.ros_domain, ": '", dds::ros_name(dds::topics::kRosFetchQuery),
              "' -> '", dds::ros_name(dds::topics::kRosFetchInstruction), "'; native run '", run_id_,
              "' on partition '", c_.common.partition, "'");
    if (!wait_until_ready()) {
      summary_.interrupted = true;
      return summary_;
    }
    node_.set_state(msg::ComponentState::kRunning);
    std::cout << "ready" << std::endl;
    auto next_diagnostics = Clock::now();
    while (!node_.stop_requested()) {
      take_answers();
      expire();
      take_statuses();
      if (!window_.full()) take_queries();
      if (Clock::now() >= next_diagnostics) {
        publish_diagnostics();
        next_diagnostics = Clock::now() + duration_cast<Clock::duration>(
                                              std::chrono::duration<double>(c_.diagnostics_period_s));
      }
      for (const auto& [cls, n] : log_limit_.drain()) log::warn(cls, ": ", n, " more like it");
      node_.status().set_queue_length(static_cast<std::uint32_t>(pending_.size()));
      const auto wait =
          std::min({node_.heartbeat(), duration_cast<nanoseconds>(next_diagnostics - Clock::now()),
                    duration_cast<nanoseconds>(window_.until_next_expiry(Clock::now()))});
      (window_.full() ? full_ : taking_).wait(std::max(wait, nanoseconds(std::chrono::milliseconds(1))));
    }
    summary_.interrupted = node_.stop_signal() != 0;
    node_.set_state(msg::ComponentState::kStopped);
    return summary_;
  }

 private:
  enum : dds_attach_t { kQueries = 1, kSensorQueries, kAnswers, kStatuses, kStop };

  // The --wait-for components serve, and their endpoints have matched ours: a query written
  // before the encoders' readers matched would be lost (volatile durability), an answer
  // written before ours matched the decoders' writers likewise.
  bool wait_until_ready() {
    const auto deadline =
        Clock::now() + duration_cast<Clock::duration>(std::chrono::duration<double>(c_.wait_timeout_s));
    if (c_.wait_for.empty()) return true;
    if (!component::wait_for_components(node_, c_.wait_for, deadline)) return false;
    std::uint32_t encoders = 0, decoders = 0;
    for (const auto& w : c_.wait_for) {
      if (w.kind == "encoder") encoders += static_cast<std::uint32_t>(w.count);
      if (w.kind == "decoder") decoders += static_cast<std::uint32_t>(w.count);
    }
    const auto left = duration_cast<nanoseconds>(deadline - Clock::now());
    if (!queries_.wait_for_readers(encoders, left) || !answers_.wait_for_writers(decoders, left))
      throw std::runtime_error("the encoders' and decoders' endpoints did not match within " +
                               std::to_string(c_.wait_timeout_s) + " s");
    return true;
  }

  void reject(const std::string& reason) {
    ++summary_.rejected;
    summary_.last_rejection = reason;
    node_.status().rejected(reason);
    if (const auto d = log_limit_.admit("rejected query"); d.emit)
      log::warn(reason, util::RateLimiter::more_like_it(d.suppressed));
  }

  void take_queries() {
    for (auto* reader : {&ros_queries_, &ros_sensor_queries_}) {
      while (!window_.full() && !node_.stop_requested()) {
        const std::size_t free =
            c_.window == 0 ? dds::Reader<msg::ros::FetchQuery>::kMaxTake : c_.window - window_.size();
        // The sensor-data reader also matches reliable writers: their samples are the other
        // reader's.
        auto got = reader == &ros_sensor_queries_
                       ? reader->take(static_cast<std::uint32_t>(free),
                                      [&](const dds_sample_info_t& info) {
                                        return !from_reliable_writer(info.publication_handle);
                                      })
                       : reader->take(static_cast<std::uint32_t>(free));
        if (got.samples.empty() && got.rejected.empty()) break;
        summary_.received += got.samples.size() + got.rejected.size();
        for (const auto& reason : got.rejected) reject(reason);
        for (const auto& query : got.samples) hand_over(query);
      }
    }
  }

  void hand_over(const msg::ros::FetchQuery& query) {
    msg::FetchQuery native;
    try {
      native = to_native_query(query, run_id_, next_seq_, component::now_ns());
    } catch (const std::invalid_argument& e) {
      reject("query '" + log::clip(query.query_id) + "' rejected: " + e.what());
      return;
    }
    ++next_seq_;
    if (!node_.write_blocking(queries_, native)) return;
    window_.sent(native.request_id, Clock::now());
    pending_[native.request_id] = Pending{query.header, query.query_id, Clock::now()};
  }

  bool from_reliable_writer(dds_instance_handle_t writer) {
    if (auto it = writer_reliable_.find(writer); it != writer_reliable_.end()) return it->second;
    bool reliable = false;
    if (dds_builtintopic_endpoint_t* ep =
            dds_get_matched_publication_data(ros_sensor_queries_.handle(), writer)) {
      dds_reliability_kind_t kind;
      dds_duration_t blocking;
      reliable = dds_qget_reliability(ep->qos, &kind, &blocking) && kind == DDS_RELIABILITY_RELIABLE;
      dds_builtintopic_free_endpoint(ep);
    }
    if (writer_reliable_.size() >= kMaxRelayed) writer_reliable_.clear();
    writer_reliable_[writer] = reliable;
    return reliable;
  }

  void take_answers() {
    answers_.take_all(
        [&](msg::Instruction&& i) {
          auto it = pending_.find(i.request_id);
          if (i.run_id != run_id_ || it == pending_.end()) return;  // another run's, or given up
          ros_answers_.write(to_ros_instruction(i, it->second.header, it->second.query_id));
          node_.status().processed(
              std::chrono::duration<double, std::milli>(Clock::now() - it->second.since).count());
          ++summary_.served;
          window_.answered(i.request_id);
          pending_.erase(it);
        },
        [&](const std::string& reason) {
          if (const auto d = log_limit_.admit("malformed instruction"); d.emit)
            log::warn(reason, util::RateLimiter::more_like_it(d.suppressed));
        });
  }

  void expire() {
    for (const auto& id : window_.expire(Clock::now())) {
      ++summary_.unanswered;
      auto it = pending_.find(id);
      const std::string query_id = it == pending_.end() ? id : it->second.query_id;
      if (it != pending_.end()) pending_.erase(it);
      node_.status().rejected("query '" + query_id + "' unanswered after " +
                              std::to_string(c_.answer_timeout_s) + " s");
      log::warn("query '", log::clip(query_id), "' unanswered after ", c_.answer_timeout_s,
                " s: given up (--answer-timeout)");
    }
  }

  void take_statuses() {
    statuses_.take_all(
        [&](msg::ComponentStatus&& st) {
          if (st.instance_id == node_.status().instance_id()) return;
          if (relayed_.size() >= kMaxRelayed && !relayed_.count(st.instance_id)) return;
          relayed_[st.instance_id] = std::move(st);
        },
        [](const std::string&) {});  // a malformed heartbeat is the workers' to count
  }

  msg::ros::DiagnosticStatus own_diagnostic() {
    msg::ros::DiagnosticStatus d;
    d.name = "aben/" + node_.status().instance_id();
    d.hardware_id = component::host_name();
    d.level = msg::ros::DiagnosticLevel::kOk;
    d.message = "serving run '" + run_id_ + "'";
    if (summary_.unanswered > 0) {
      d.level = msg::ros::DiagnosticLevel::kWarn;
      d.message += "; " + std::to_string(summary_.unanswered) + " queries unanswered";
    }
    d.values = {kv("kind", "gateway"),
                kv("served", std::to_string(summary_.served)),
                kv("rejected", std::to_string(summary_.rejected)),
                kv("last_reason", summary_.last_rejection),
                kv("received", std::to_string(summary_.received)),
                kv("unanswered", std::to_string(summary_.unanswered)),
                kv("in_flight", std::to_string(pending_.size())),
                kv("run_id", run_id_),
                kv("partition", c_.common.partition),
                kv("ros_domain", std::to_string(c_.ros_domain))};
    return d;
  }

  void publish_diagnostics() {
    const std::int64_t now = component::now_ns();
    const auto stale_after = static_cast<std::int64_t>(3 * c_.common.status_period_s * 1e9);
    msg::ros::DiagnosticArray a;
    a.header.stamp = msg::ros::time_from_ns(now);
    a.status.push_back(own_diagnostic());
    for (auto it = relayed_.begin(); it != relayed_.end();) {
      if (now - it->second.status_time_ns > kForgetAfterNs) {
        it = relayed_.erase(it);
        continue;
      }
      a.status.push_back(to_diagnostic(it->second, now, stale_after));
      ++it;
    }
    ros_diagnostics_.write(a);
    ++summary_.diagnostics;
  }

  const GatewayConfig& c_;
  component::Node node_;
  std::string run_id_;
  dds::Participant ros_;
  dds::Topic<msg::ros::FetchQuery> ros_query_topic_;
  dds::Topic<msg::ros::FetchInstruction> ros_answer_topic_;
  dds::Topic<msg::ros::DiagnosticArray> ros_diagnostics_topic_;
  dds::Reader<msg::ros::FetchQuery> ros_queries_, ros_sensor_queries_;
  dds::Writer<msg::ros::FetchInstruction> ros_answers_;
  dds::Writer<msg::ros::DiagnosticArray> ros_diagnostics_;
  dds::Topic<msg::FetchQuery> query_topic_;
  dds::Topic<msg::Instruction> instruction_topic_;
  dds::Topic<msg::ComponentStatus> status_topic_;
  dds::Writer<msg::FetchQuery> queries_;
  dds::Reader<msg::Instruction> answers_;
  dds::Reader<msg::ComponentStatus> statuses_;
  dds::WaitSet taking_, full_;  // the waits while queries can be taken, and while the window is full
  component::InFlightWindow window_;
  std::map<std::string, Pending> pending_;
  std::map<dds_instance_handle_t, bool> writer_reliable_;
  std::map<std::string, msg::ComponentStatus> relayed_;
  std::uint64_t next_seq_ = 0;
  GatewaySummary summary_;
  util::RateLimiter log_limit_;
};

}  // namespace

GatewaySummary run_gateway(const GatewayConfig& config) { return Gateway(config).run(); }

}  // namespace aben::gateway
