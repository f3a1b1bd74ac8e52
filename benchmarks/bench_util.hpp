#pragma once
// Timing helpers shared by the benchmarks: the best and median wall time of repeated calls (with
// the process CPU time of the call that used the least), the load average and the CPU's name,
// recorded beside every run because the machine is shared.
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

namespace aben::bench {

struct Timing {
  double best = 0, median = 0;  // wall seconds per call
  double cpu_best = 0;          // process CPU seconds of the call with the best CPU time: with
                                // OPENBLAS_NUM_THREADS=1 the load-independent work figure
  int reps = 0;                 // timed calls
};

// CPU seconds of this process so far, all threads.
inline double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Runs fn once to warm up (allocations, OpenBLAS threads), then repeats it until `min_seconds`
// have passed and at least `min_reps` times, at most `max_reps` times. The machine is shared, so
// the BEST time is the figure to compare (the one least disturbed by other processes); the
// median is kept to show the spread.
inline Timing time_call(const std::function<void()>& fn, double min_seconds = 0.4, int min_reps = 3,
                        int max_reps = 200) {
  fn();
  std::vector<double> t;
  double cpu_best = 1e300;
  const auto start = std::chrono::steady_clock::now();
  while (static_cast<int>(t.size()) < min_reps ||
         std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() < min_seconds) {
    const auto a = std::chrono::steady_clock::now();
    const double c0 = cpu_seconds();
    fn();
    cpu_best = std::min(cpu_best, cpu_seconds() - c0);
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count());
    if (static_cast<int>(t.size()) >= max_reps) break;
  }
  std::sort(t.begin(), t.end());
  return {t.front(), t[t.size() / 2], cpu_best, static_cast<int>(t.size())};
}

// The 1-minute load average, or -1 where /proc/loadavg cannot be read.
inline double load_average() {
  double l = -1;
  if (std::FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf", &l) != 1) l = -1;
    std::fclose(f);
  }
  return l;
}

// The "model name" of /proc/cpuinfo.
inline std::string cpu_name() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown";
}

}  // namespace aben::bench
