#pragma once
// aben's thread helpers, one home for each pattern:
//   parallel_for   a loop whose items are handed out in blocks to a few threads (metrics, the
//                  simulator's rendering);
//   BoundedQueue   a producer/consumer queue with a capacity (the feature cache's loader);
//   WorkerPair     (worker_pair.hpp) one persistent helper thread, for gemm's two halves.
// The first exception thrown by any worker is rethrown to the caller.
#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace aben::util {

// 0 means "one per hardware thread".
inline int resolve_threads(int threads) {
  if (threads > 0) return threads;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : static_cast<int>(hw);
}

// Calls body(i) for every i in [0, n), `block` items at a time per thread. `on_block(done)`
// (optional) is called, serialised, after each finished block with its number of items.
inline void parallel_for(std::size_t n, int threads, const std::function<void(std::size_t)>& body,
                         const std::function<void(std::size_t)>& on_block = {}, std::size_t block = 32) {
  const int workers = static_cast<int>(
      std::min<std::size_t>(static_cast<std::size_t>(resolve_threads(threads)), std::max<std::size_t>(n, 1)));
  block = std::max<std::size_t>(block, 1);
  std::atomic<std::size_t> next{0};
  std::exception_ptr error;
  std::mutex mutex;
  auto work = [&] {
    for (;;) {
      const std::size_t begin = next.fetch_add(block);
      if (begin >= n) return;
      const std::size_t end = std::min(n, begin + block);
      try {
        for (std::size_t i = begin; i < end; ++i) body(i);
      } catch (...) {
        std::lock_guard lock(mutex);
        if (!error) error = std::current_exception();
        next.store(n);
        return;
      }
      if (on_block) {
        std::lock_guard lock(mutex);
        on_block(end - begin);
      }
    }
  };
  if (workers <= 1) {
    work();
  } else {
    std::vector<std::thread> pool;
    pool.reserve(static_cast<std::size_t>(workers - 1));
    for (int t = 1; t < workers; ++t) pool.emplace_back(work);
    work();
    for (auto& th : pool) th.join();
  }
  if (error) std::rethrow_exception(error);
}

// push() blocks while `capacity` items wait; pop() blocks until an item comes or the producer
// calls finish(). close() (the consumer gives up) unblocks both sides for good.
template <typename T>
class BoundedQueue {
 public:
  explicit BoundedQueue(std::size_t capacity) : capacity_(std::max<std::size_t>(capacity, 1)) {}

  void push(T item) {
    std::unique_lock lock(mu_);
    not_full_.wait(lock, [&] { return items_.size() < capacity_ || closed_; });
    if (closed_) return;
    items_.push_back(std::move(item));
    not_empty_.notify_one();
  }
  // False when the queue is finished (or closed) and empty.
  bool pop(T* item) {
    std::unique_lock lock(mu_);
    not_empty_.wait(lock, [&] { return !items_.empty() || finished_ || closed_; });
    return take_front(item);
  }
  bool try_pop(T* item) {
    std::lock_guard lock(mu_);
    return take_front(item);
  }
  void finish() {
    std::lock_guard lock(mu_);
    finished_ = true;
    not_empty_.notify_all();
  }
  void close() {
    std::lock_guard lock(mu_);
    closed_ = true;
    not_full_.notify_all();
    not_empty_.notify_all();
  }

 private:
  bool take_front(T* item) {
    if (items_.empty()) return false;
    *item = std::move(items_.front());
    items_.pop_front();
    not_full_.notify_one();
    return true;
  }

  std::mutex mu_;
  std::condition_variable not_full_, not_empty_;
  std::deque<T> items_;
  std::size_t capacity_;
  bool finished_ = false, closed_ = false;
};

}  // namespace aben::util
