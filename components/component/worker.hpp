#pragma once
// The waitset loop shared by the two kinds of worker (aben-encoder, aben-decoder): take inputs,
// share them with the peers of the same kind (WorkShare), call the component's pure
// process step on what this worker owns, write the outputs, publish heartbeats.
//
//   readers: In, Out (to see which requests are done), ComponentStatus (the peers'
//            heartbeats); writer: Out. No reader has resource limits: the capture's window
//            bounds what honest writers send, and the caps below bound the rest.
// One waitset holds their data conditions and the stop conditions; it wakes at least every
// `tick` to expire silent peers. Dynamic batching (`batch_wait`, batch_wait.hpp) waits on the
// same waitset while it gathers a batch, so nothing else waits meanwhile.
#include <algorithm>
#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "aben/util/rate_limit.hpp"
#include "component/batch_wait.hpp"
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
  // Dynamic batching: with fewer than `batch` inputs queued, wait up to this long after the
  // oldest was queued for more before calling process() (0: never wait; see batch_wait.hpp).
  std::chrono::milliseconds batch_wait{0};
  std::chrono::milliseconds tick{250};
  // Inputs held (queued or parked) per run and in all: beyond them new inputs are dropped and
  // counted. An honest capture holds at most its --window (32) unanswered queries per run, so
  // only writers that ignore flow control reach these.
  std::size_t max_pending_per_run = 1024;
  std::size_t max_pending = 4096;
};

struct WorkerSummary {
  std::uint64_t processed = 0, rejected = 0, claimed = 0;
  std::uint64_t batches = 0;           // process() calls (processed / batches: the mean batch)
  std::uint64_t held_max = 0;          // most inputs held at once (queued + parked)
  std::uint64_t dropped_over_cap = 0;  // inputs beyond max_pending(_per_run)
  std::uint64_t foreign_outputs = 0;   // outputs of unknown workers, not taken as done
  std::uint64_t malformed_heartbeats = 0;
  bool interrupted = false;
};

// The state of one worker's loop: its endpoints, the work share, the local queue.
template <typename In, typename Out>
class WorkerLoop {
 public:
  using Clock = std::chrono::steady_clock;

  WorkerLoop(Node& node, const WorkerOptions& options)
      : node_(node),
        options_(options),
        in_topic_(node.participant()),
        out_topic_(node.participant()),
        status_topic_(node.participant()),
        inputs_(node.participant(), in_topic_, dds::reader_qos(dds::MessageTraits<In>::kTopic),
                node.partitions()),
        outputs_seen_(node.participant(), out_topic_,
                      dds::reader_qos(dds::MessageTraits<Out>::kTopic, dds::ReaderRole::kObserver),
                      node.partitions()),
        peers_(node.participant(), status_topic_, dds::reader_qos(dds::topics::kComponentStatus),
               node.partitions()),
        writer_(node.participant(), out_topic_, dds::writer_qos(dds::MessageTraits<Out>::kTopic),
                node.partitions()),
        waitset_(node.participant()),
        kind_(node.status().kind()),
        share_(node.status().instance_id(), options.share) {
    check_batch_wait(options.batch_wait, options.share);
    waitset_.attach(inputs_.data_condition(), kInputs);
    waitset_.attach(outputs_seen_.data_condition(), kSeen);
    waitset_.attach(peers_.data_condition(), kPeers);
    node.attach_stop(waitset_, kStop);
  }

  template <typename Process>
  WorkerSummary run(Process&& process) {
    const std::size_t batch = static_cast<std::size_t>(std::max(1, options_.batch));
    node_.set_state(msg::ComponentState::kRunning);
    while (!node_.stop_requested()) {
      const auto hb = node_.heartbeat();
      const auto bound = std::min<std::chrono::nanoseconds>(hb, options_.tick);
      if (queue_.empty()) {
        waitset_.wait(bound);
      } else if (const auto left = gather_left(batch, Clock::now()); left > Clock::duration::zero()) {
        waitset_.wait(std::min<std::chrono::nanoseconds>(bound, left));  // gathering a batch
      }
      if (node_.stop_requested()) break;
      drain_peers();
      take_outputs_seen();
      take_inputs();
      log_held_back_rejections();
      summary_.held_max = std::max<std::uint64_t>(summary_.held_max, queue_.size() + share_.parked());
      node_.status().set_queue_length(static_cast<std::uint32_t>(queue_.size() + share_.parked()));
      if (queue_.empty()) continue;
      // Still gathering: back to the waitset, which wakes on new inputs or at the deadline.
      if (gather_left(batch, Clock::now()) > Clock::duration::zero()) continue;
      // One batch, then back to the waitset so heartbeats, peers and stops stay current.
      const std::size_t n = std::min(batch, queue_.size());
      std::vector<In> work;
      work.reserve(n);
      for (std::size_t i = 0; i < n; ++i) work.push_back(std::move(queue_[i].in));
      queue_.erase(queue_.begin(), queue_.begin() + static_cast<std::ptrdiff_t>(n));
      process_batch(work, process);
    }
    summary_.interrupted = node_.stop_requested();
    return summary_;
  }

 private:
  enum : dds_attach_t { kInputs = 1, kSeen, kPeers, kStop };

  // How long the queue may still gather inputs before it must be processed (zero: now).
  Clock::duration gather_left(std::size_t batch, Clock::time_point now) const {
    if (queue_.empty()) return Clock::duration::zero();
    const auto oldest = std::min_element(queue_.begin(), queue_.end(), [](const Queued& a, const Queued& b) {
                          return a.at < b.at;
                        })->at;
    return batch_wait_left(queue_.size(), batch, oldest, now, options_.batch_wait);
  }
  // Queues an input with the time it was queued (the start of its batch wait).
  void enqueue(In&& in, Clock::time_point at) { queue_.push_back(Queued{std::move(in), at}); }

  void drain_peers() {
    bool changed = false;
    peers_.take_all(
        [&](msg::ComponentStatus&& st) {
          if (st.kind == kind_) changed |= share_.observe(st.instance_id, takes_work(st.state), Clock::now());
        },
        [&](const std::string& reason) {
          ++summary_.malformed_heartbeats;
          reject("malformed heartbeat", "malformed heartbeat: " + reason);
        });
    changed |= share_.expire(Clock::now());
    if (changed) {
      std::string view;
      for (const auto& id : share_.live()) view += id + " ";
      log::info("live ", msg::to_string(kind_), "s: ", view);
    }
  }

  // Outputs of known workers mark their requests done; others are counted and ignored (a
  // forger must not make the real workers skip their work).
  void take_outputs_seen() {
    outputs_seen_.take_all(
        [&](Out&& o) {
          if (share_.knows(o.worker_id)) {
            share_.done(o.request_id, o.worker_id, Clock::now());
          } else {
            ++summary_.foreign_outputs;
            log::debug("output of request '", log::clip(o.request_id), "' from unknown worker '",
                       log::clip(o.worker_id), "' not taken as done");
          }
        },
        [](const std::string&) {});  // malformed outputs are their consumer's to count
  }

  // Whether another input of `run_id` fits under the caps.
  bool has_room_for(const std::string& run_id) const {
    if (queue_.size() + share_.parked() >= options_.max_pending) return false;
    std::size_t held = share_.parked_if([&](const In& in) { return in.run_id == run_id; });
    for (const auto& q : queue_) held += q.in.run_id == run_id ? 1 : 0;
    return held < options_.max_pending_per_run;
  }

  // Queues what this worker owns, parks what its peers own, and claims what they left.
  void take_inputs() {
    inputs_.take_all(
        [&](In&& in) {
          if (share_.is_done(in.request_id)) return;
          if (!has_room_for(in.run_id)) {
            ++summary_.dropped_over_cap;
            reject("over the cap",
                   "request '" + log::clip(in.request_id) + "' dropped: over the cap of inputs held (" +
                       std::to_string(options_.max_pending_per_run) + " per run, " +
                       std::to_string(options_.max_pending) + " in all); its writer ignores flow control");
            return;
          }
          if (share_.owns(in.request_id)) {
            enqueue(std::move(in), Clock::now());
          } else {
            const std::string id = in.request_id;  // not in.request_id: `in` is moved from below
            share_.park(id, std::move(in), Clock::now());
          }
        },
        [&](const std::string& reason) { reject(field_of(reason), reason); });
    std::vector<In> claimed = share_.claim(Clock::now());
    if (claimed.empty()) return;
    log::info("claiming ", claimed.size(), " request(s), from '", log::clip(claimed.front().request_id),
              "' (their owner is gone, late or stalled)");
    summary_.claimed += claimed.size();
    // Claimed requests have waited already (for their owner): they start with their wait spent.
    const auto spent = Clock::now() - std::chrono::duration_cast<Clock::duration>(options_.batch_wait);
    for (auto& in : claimed) enqueue(std::move(in), spent);
  }

  template <typename Process>
  void process_batch(const std::vector<In>& work, Process& process) {
    const auto t0 = Clock::now();
    std::vector<Processed<Out>> results = process(work);
    ++summary_.batches;
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count() /
                      static_cast<double>(work.size());
    for (std::size_t i = 0; i < results.size() && i < work.size(); ++i) {
      const std::string& request = work[i].request_id;
      auto& r = results[i];
      if (!r.output) {
        reject("rejected input", "request '" + log::clip(request) + "' rejected: " + r.error);
        share_.done(request);
        continue;
      }
      if (writer_.matched_readers() == 0 && !writer_.wait_for_readers(1, std::chrono::seconds(10)))
        log::warn("no reader on '", writer_.topic_name(), "' yet; writing anyway");
      try {
        if (!node_.write_blocking(writer_, *r.output)) return;
      } catch (const std::invalid_argument& e) {  // the output failed its own validation
        reject("rejected output", "request '" + log::clip(request) + "': output rejected: " + e.what());
        share_.done(request);
        continue;
      }
      share_.done(request);
      ++summary_.processed;
      node_.status().processed(ms);
    }
  }

  // Counts every rejection; logs at most one line per class a second (a flood of bad samples
  // must not become a flood of log lines), with the count of those held back.
  void reject(std::string_view reason_class, const std::string& reason) {
    ++summary_.rejected;
    node_.status().rejected(reason);
    if (const auto d = log_limiter_.admit(reason_class); d.emit)
      log::warn(reason, util::RateLimiter::more_like_it(d.suppressed));
  }
  // The field a reader's rejection names ("... rejected: FetchQuery.target: ..." ->
  // "FetchQuery.target"), so each kind of malformed input gets its own line a second. The
  // field names are our validation's, never a peer's text.
  static std::string field_of(const std::string& reason) {
    const auto at = reason.rfind("rejected: ");
    if (at == std::string::npos) return "malformed input";
    const auto start = at + 10, end = reason.find(':', start);
    return end == std::string::npos ? "malformed input"
                                    : reason.substr(start, std::min<std::size_t>(end - start, 64));
  }
  void log_held_back_rejections() {
    for (const auto& [reason_class, n] : log_limiter_.drain())
      log::warn(reason_class, ": ", n, " more like it");
  }

  Node& node_;
  WorkerOptions options_;
  dds::Topic<In> in_topic_;
  dds::Topic<Out> out_topic_;
  dds::Topic<msg::ComponentStatus> status_topic_;
  dds::Reader<In> inputs_;
  dds::Reader<Out> outputs_seen_;  // the peers' outputs, as an observer (seen, never throttled)
  dds::Reader<msg::ComponentStatus> peers_;
  dds::Writer<Out> writer_;
  dds::WaitSet waitset_;
  msg::ComponentKind kind_;
  WorkShare<In> share_;
  struct Queued {
    In in;
    Clock::time_point at;  // when it was queued: the start of its batch wait
  };
  std::vector<Queued> queue_;
  WorkerSummary summary_;
  util::RateLimiter log_limiter_;
};

// The summary line a worker prints at exit: "processed=N rejected=N claimed=N batches=N ...".
inline std::string describe(const WorkerSummary& s) {
  return "processed=" + std::to_string(s.processed) + " rejected=" + std::to_string(s.rejected) +
         " claimed=" + std::to_string(s.claimed) + " batches=" + std::to_string(s.batches) +
         " held_max=" + std::to_string(s.held_max) +
         " dropped_over_cap=" + std::to_string(s.dropped_over_cap) +
         " foreign_outputs=" + std::to_string(s.foreign_outputs) +
         " malformed_heartbeats=" + std::to_string(s.malformed_heartbeats);
}

// `process(const std::vector<In>&) -> std::vector<Processed<Out>>` (same length). Runs until
// a stop is requested. QoS from the topic table (dds/topics.hpp): the inputs as their consumer,
// the peers' outputs as an observer (seen, never throttled).
template <typename In, typename Out, typename Process>
WorkerSummary run_worker(Node& node, const WorkerOptions& options, Process&& process) {
  WorkerLoop<In, Out> loop(node, options);
  return loop.run(process);
}

}  // namespace aben::component
