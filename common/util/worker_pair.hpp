#pragma once
// A persistent helper thread for splitting one piece of work in two (the machine has 2 cores):
// run(a, b) runs b on the helper and a on the caller, and returns when both are done. Used by
// gemm() to run Eigen's single-threaded kernels on both cores (two halves of C) without OpenMP.
// Header-only and free of Eigen so benchmarks built with other Eigen settings can use it.
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>

namespace aben::util {

class WorkerPair {
 public:
  WorkerPair() : helper_([this] { loop(); }) {}
  ~WorkerPair() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      stop_ = true;
    }
    cv_.notify_all();
    helper_.join();
  }
  WorkerPair(const WorkerPair&) = delete;
  WorkerPair& operator=(const WorkerPair&) = delete;

  // Not re-entrant: one run() at a time (callers serialise; gemm() holds run_mu_).
  void run(const std::function<void()>& a, const std::function<void()>& b) {
    std::lock_guard<std::mutex> serial(run_mu_);
    {
      std::lock_guard<std::mutex> lock(mu_);
      task_ = &b;
      error_ = nullptr;
      done_ = false;
    }
    cv_.notify_all();
    std::exception_ptr mine;
    try {
      a();
    } catch (...) {
      mine = std::current_exception();
    }
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait(lock, [this] { return done_; });
    if (mine) std::rethrow_exception(mine);
    if (error_) std::rethrow_exception(error_);
  }

  // Non-blocking variant for nested callers: false when another run() is in progress.
  bool try_run(const std::function<void()>& a, const std::function<void()>& b) {
    std::unique_lock<std::mutex> serial(run_mu_, std::try_to_lock);
    if (!serial.owns_lock()) return false;
    serial.unlock();
    run(a, b);
    return true;
  }

 private:
  void loop() {
    std::unique_lock<std::mutex> lock(mu_);
    for (;;) {
      cv_.wait(lock, [this] { return stop_ || task_ != nullptr; });
      if (stop_) return;
      const std::function<void()>* t = task_;
      task_ = nullptr;
      lock.unlock();
      std::exception_ptr err;
      try {
        (*t)();
      } catch (...) {
        err = std::current_exception();
      }
      lock.lock();
      error_ = err;
      done_ = true;
      cv_.notify_all();
    }
  }

  std::mutex run_mu_;
  std::mutex mu_;
  std::condition_variable cv_;
  const std::function<void()>* task_ = nullptr;
  std::exception_ptr error_;
  bool done_ = false;
  bool stop_ = false;
  std::thread helper_;
};

}  // namespace aben::util
