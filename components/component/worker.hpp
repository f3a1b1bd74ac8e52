#pragma once
// The waitset loop shared by the two kinds of worker (aben-encoder, aben-decoder): take inputs,
// share them with the peers of the same kind (WorkShare), call the component's pure
// process step on what this worker owns, write the outputs, publish heartbeats.
//
//   readers: In (bounded: images / feature maps), Out (to see which requests are done),
//            ComponentStatus (the peers' heartbeats); writer: Out.
// One waitset holds their data conditions and the stop conditions; it wakes at least every
// `tick` to expire silent peers.
#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "component/node.hpp"
#include "component/work_share.hpp"

namespace aben::component {

// What process() returns for each input: an output, or why it was rejected.
template <typename Out>
struct Processed {
  std::optional<Out> output;
  std::string error;  // the reason (naming the field) when output is empty
};

struct WorkerOptions {
  WorkShareOptions share;
  int batch = 1;  // inputs per process() call
  std::chrono::milliseconds tick{250};
};

struct WorkerSummary {
  std::uint64_t processed = 0, rejected = 0, claimed = 0, parked_max = 0;
  bool interrupted = false;
};

inline bool alive_state(msg::ComponentState s) {
  return s == msg::ComponentState::kStarting || s == msg::ComponentState::kRunning ||
         s == msg::ComponentState::kIdle;
}

// `process(const std::vector<In>&) -> std::vector<Processed<Out>>` (same length). Runs until
// a stop is requested. QoS from the topic table (dds/topics.hpp): the inputs as their consumer,
// the peers' outputs as an observer (seen, never throttled).
template <typename In, typename Out, typename Process>
WorkerSummary run_worker(Node& node, const WorkerOptions& options, Process&& process) {
  using Clock = std::chrono::steady_clock;
  auto& part = node.participant();
  const auto& parts = node.partitions();
  dds::Topic<In> in_topic(part);
  dds::Topic<Out> out_topic(part);
  dds::Topic<msg::ComponentStatus> status_topic(part);
  const dds::TopicInfo& in_row = dds::MessageTraits<In>::kTopic;
  const dds::TopicInfo& out_row = dds::MessageTraits<Out>::kTopic;
  dds::Reader<In> inputs(part, in_topic, dds::reader_qos(in_row), parts);
  dds::Reader<Out> outputs_seen(part, out_topic, dds::reader_qos(out_row, dds::ReaderRole::kObserver), parts);
  dds::Reader<msg::ComponentStatus> peers(part, status_topic, dds::reader_qos(dds::topics::kComponentStatus),
                                          parts);
  dds::Writer<Out> writer(part, out_topic, dds::writer_qos(out_row), parts);

  enum : dds_attach_t { kInputs = 1, kSeen, kPeers, kStop };
  dds::WaitSet ws(part);
  ws.attach(inputs.data_condition(), kInputs);
  ws.attach(outputs_seen.data_condition(), kSeen);
  ws.attach(peers.data_condition(), kPeers);
  node.attach_stop(ws, kStop);

  const msg::ComponentKind kind = node.status().kind();
  WorkShare<In> share(node.status().instance_id(), options.share);
  WorkerSummary summary;
  std::vector<In> queue;
  const std::size_t batch = static_cast<std::size_t>(std::max(1, options.batch));

  auto drain_seen = [&] {
    for (;;) {
      auto got = outputs_seen.take();
      if (got.samples.empty() && got.rejected.empty()) break;
      for (const auto& o : got.samples) share.done(o.request_id);
    }
  };
  auto drain_peers = [&] {
    bool changed = false;
    for (;;) {
      auto got = peers.take();
      if (got.samples.empty() && got.rejected.empty()) break;
      for (const auto& st : got.samples)
        if (st.kind == kind) changed |= share.observe(st.instance_id, alive_state(st.state), Clock::now());
    }
    changed |= share.expire(Clock::now());
    if (changed) {
      std::string view;
      for (const auto& id : share.live()) view += id + " ";
      log::info("live ", msg::to_string(kind), "s: ", view);
    }
  };

  node.set_state(msg::ComponentState::kRunning);
  while (!node.stop_requested()) {
    const auto hb = node.heartbeat();
    if (queue.empty()) ws.wait(std::min<std::chrono::nanoseconds>(hb, options.tick));
    if (node.stop_requested()) break;
    drain_peers();
    drain_seen();
    for (;;) {
      auto got = inputs.take();
      if (got.samples.empty() && got.rejected.empty()) break;
      for (const auto& r : got.rejected) {
        ++summary.rejected;
        node.status().rejected(r);
        log::warn(r);
      }
      for (auto& in : got.samples) {
        if (share.is_done(in.request_id)) continue;
        if (share.owns(in.request_id)) {
          queue.push_back(std::move(in));
        } else {
          const std::string id = in.request_id;  // not in.request_id: `in` is moved from below
          share.park(id, std::move(in), Clock::now());
        }
      }
    }
    for (auto& in : share.claim(Clock::now())) {
      ++summary.claimed;
      log::info("claiming request '", in.request_id, "' (its owner is gone or late)");
      queue.push_back(std::move(in));
    }
    summary.parked_max = std::max<std::uint64_t>(summary.parked_max, share.parked());
    node.status().set_queue_length(static_cast<std::uint32_t>(queue.size() + share.parked()));
    if (queue.empty()) continue;

    // One batch, then back to the waitset so heartbeats, peers and stops stay current.
    const std::size_t n = std::min(batch, queue.size());
    std::vector<In> work(std::make_move_iterator(queue.begin()), std::make_move_iterator(queue.begin() + n));
    queue.erase(queue.begin(), queue.begin() + n);
    const auto t0 = Clock::now();
    std::vector<Processed<Out>> results = process(work);
    const double ms =
        std::chrono::duration<double, std::milli>(Clock::now() - t0).count() / static_cast<double>(n);
    for (std::size_t i = 0; i < results.size() && i < work.size(); ++i) {
      auto& r = results[i];
      if (!r.output) {
        ++summary.rejected;
        const std::string reason = "request '" + work[i].request_id + "' rejected: " + r.error;
        node.status().rejected(reason);
        log::warn(reason);
        share.done(work[i].request_id);
        continue;
      }
      if (writer.matched_readers() == 0 && !writer.wait_for_readers(1, std::chrono::seconds(10)))
        log::warn("no reader on '", writer.topic_name(), "' yet; writing anyway");
      try {
        if (!node.write_blocking(writer, *r.output)) break;
      } catch (const std::invalid_argument& e) {  // the output failed its own validation
        ++summary.rejected;
        node.status().rejected(e.what());
        log::warn("request '", work[i].request_id, "': output rejected: ", e.what());
        share.done(work[i].request_id);
        continue;
      }
      share.done(work[i].request_id);
      ++summary.processed;
      node.status().processed(ms);
    }
  }
  summary.interrupted = node.stop_requested();
  return summary;
}

}  // namespace aben::component
