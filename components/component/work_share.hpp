#pragma once
// Load sharing among the workers of one kind (encoders, decoders) without a coordinator.
//
// Protocol (docs/components.md, "Distributed evaluation"):
//   * Every worker receives every input sample (DDS fan-out) and sees the heartbeats of its
//     peers. The live set is {self} plus every peer of the same kind whose last heartbeat
//     (state starting/running/idle) arrived less than `dead_after` ago.
//   * The owner of a request is live[fnv1a64(request_id) % live.size()] (live sorted by
//     instance id): a deterministic assignment, so in normal operation each query is
//     handled once.
//   * A worker processes what it owns and PARKS the rest until it sees the output of that
//     request (EncodedFeatures for encoders, Instruction for decoders) and forgets it.
//   * When a peer dies (its heartbeats stop, or it says stopped/failed), the owners are
//     recomputed over the new live set and every parked request that is now ours is
//     claimed and processed: the dead worker's unfinished requests are redone. A request
//     parked longer than `stale_after` is claimed too (a safety net for views that
//     disagreed at start-up). Duplicates are possible only around a view change; the
//     metrics component keeps the first result per request id.
//   * Only outputs of known workers (self, or a live peer) count as done, so a process that
//     forges outputs does not make the real workers skip their work. A peer that owns parked
//     requests but has shown no output for `stall_after` is passed over: its requests are
//     claimed, so a forged heartbeat of a worker that does nothing holds work only that long.
// Pure logic, no DDS: the component feeds it heartbeats, inputs and outputs.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <deque>
#include <map>
#include <string>
#include <string_view>
#include <unordered_set>
#include <vector>

#include "aben/util/hash.hpp"

namespace aben::component {

struct WorkShareOptions {
  std::chrono::milliseconds dead_after{3000};    // a peer without heartbeat this long is dead
  std::chrono::milliseconds stale_after{60000};  // a parked request this old is claimed (0 = never)
  // A peer that owns parked requests and shows no output this long (since it joined or since
  // its last output) is passed over for them (0 = never).
  std::chrono::milliseconds stall_after{10000};
  std::size_t remember_done = 100000;  // request ids remembered as done
  std::size_t max_peers = 256;         // heartbeats of further new instances are ignored
};

template <typename T>
class WorkShare {
 public:
  using Clock = std::chrono::steady_clock;

  WorkShare(std::string self, WorkShareOptions options = {}) : self_(std::move(self)), options_(options) {}

  // A heartbeat of a peer of the same kind; alive = false when it says stopped/failed.
  // Returns true when the live set changed.
  bool observe(const std::string& instance, bool alive, Clock::time_point now) {
    if (instance == self_) return false;
    if (!alive) return peers_.erase(instance) > 0;
    auto it = peers_.find(instance);
    if (it == peers_.end()) {
      if (peers_.size() >= options_.max_peers) return false;  // a flood of forged instances stays bounded
      peers_.emplace(instance, Peer{now, now});               // joining counts as its first sign of progress
      return true;
    }
    it->second.heard = now;
    return false;
  }
  // Self, or a live peer: whose outputs count.
  bool knows(const std::string& instance) const { return instance == self_ || peers_.count(instance) > 0; }
  // Drops peers silent for dead_after. Returns true when the live set changed.
  bool expire(Clock::time_point now) {
    bool changed = false;
    for (auto it = peers_.begin(); it != peers_.end();) {
      if (now - it->second.heard > options_.dead_after) {
        it = peers_.erase(it);
        changed = true;
      } else {
        ++it;
      }
    }
    return changed;
  }

  std::vector<std::string> live() const {
    std::vector<std::string> v{self_};
    for (const auto& [id, peer] : peers_) v.push_back(id);
    std::sort(v.begin(), v.end());
    return v;
  }
  static const std::string& owner_of(std::string_view request_id, const std::vector<std::string>& live) {
    return live[util::fnv1a64(request_id) % live.size()];
  }
  bool owns(std::string_view request_id) const { return owner_of(request_id, live()) == self_; }

  // Keeps an input owned by another worker until its output is seen.
  void park(const std::string& request_id, T item, Clock::time_point now) {
    if (is_done(request_id)) return;
    parked_.insert_or_assign(request_id, Parked{std::move(item), now});
  }
  // The output of a request was seen from `worker` (a known one: see knows()).
  void done(const std::string& request_id, const std::string& worker, Clock::time_point now) {
    auto it = peers_.find(worker);
    if (it != peers_.end()) it->second.last_output = now;
    done(request_id);
  }
  // This worker finished (or rejected) a request.
  void done(const std::string& request_id) {
    parked_.erase(request_id);
    if (done_set_.insert(request_id).second) {
      done_order_.push_back(request_id);
      if (done_order_.size() > options_.remember_done) {
        done_set_.erase(done_order_.front());
        done_order_.pop_front();
      }
    }
  }
  bool is_done(const std::string& request_id) const { return done_set_.count(request_id) > 0; }

  // Removes and returns the parked items that are now ours (owner recomputed over the
  // current live set), stale, or left with a stalled owner, in request-id order.
  std::vector<T> claim(Clock::time_point now) {
    std::vector<T> out;
    const auto l = live();
    for (auto it = parked_.begin(); it != parked_.end();) {
      const bool stale = options_.stale_after.count() > 0 && now - it->second.since > options_.stale_after;
      const std::string& owner = owner_of(it->first, l);
      if (owner == self_ || stale || stalled(owner, it->second.since, now)) {
        out.push_back(std::move(it->second.item));
        it = parked_.erase(it);
      } else {
        ++it;
      }
    }
    return out;
  }

  std::size_t parked() const { return parked_.size(); }
  template <typename Pred>
  std::size_t parked_if(Pred&& pred) const {
    std::size_t n = 0;
    for (const auto& [id, p] : parked_) n += pred(p.item) ? 1 : 0;
    return n;
  }
  const std::string& self() const { return self_; }

 private:
  struct Parked {
    T item;
    Clock::time_point since;
  };
  struct Peer {
    Clock::time_point heard;        // its last heartbeat
    Clock::time_point last_output;  // its last output seen, or when it joined
  };
  // Whether `owner` has shown no output for stall_after while a request parked at `since` waits.
  bool stalled(const std::string& owner, Clock::time_point since, Clock::time_point now) const {
    if (options_.stall_after.count() <= 0) return false;
    auto it = peers_.find(owner);
    if (it == peers_.end()) return false;
    return now - since > options_.stall_after && now - it->second.last_output > options_.stall_after;
  }
  std::string self_;
  WorkShareOptions options_;
  std::map<std::string, Peer> peers_;
  std::map<std::string, Parked> parked_;
  std::unordered_set<std::string> done_set_;
  std::deque<std::string> done_order_;
};

}  // namespace aben::component
