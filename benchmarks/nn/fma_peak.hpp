#pragma once
// The machine's measured FMA peak (independent FMA chains, per thread), so GEMM figures can be
// given as a share of what the cores can do.
#include <immintrin.h>

#include <algorithm>
#include <chrono>
#include <thread>
#include <vector>

namespace aben::bench {

// FP32 FMA throughput of one thread: 12 independent accumulators of 16 (AVX-512) or 8 (AVX2)
// floats. Each kernel is compiled for its own ISA (function-level target) and only called after
// a run-time check (cpu_has_fma_width), so the benchmark builds and runs on any x86-64 and needs
// no #if __AVX512F__ / __FMA__ guard: a portable build still measures the AVX-512 peak.
// `lanes` receives the 12 accumulators (12 * width floats), summed by the caller.
__attribute__((target("avx512f"))) inline void fma_chains_avx512(long iters, float* lanes) {
  __m512 acc[12];
  for (auto& v : acc) v = _mm512_set1_ps(1.0f);
  const __m512 m = _mm512_set1_ps(0.999999f), c = _mm512_set1_ps(1e-7f);
  for (long i = 0; i < iters; ++i)
    for (auto& v : acc) v = _mm512_fmadd_ps(v, m, c);
  for (int i = 0; i < 12; ++i) _mm512_storeu_ps(lanes + 16 * i, acc[i]);
}

__attribute__((target("avx2,fma"))) inline void fma_chains_avx2(long iters, float* lanes) {
  __m256 acc[12];
  for (auto& v : acc) v = _mm256_set1_ps(1.0f);
  const __m256 m = _mm256_set1_ps(0.999999f), c = _mm256_set1_ps(1e-7f);
  for (long i = 0; i < iters; ++i)
    for (auto& v : acc) v = _mm256_fmadd_ps(v, m, c);
  for (int i = 0; i < 12; ++i) _mm256_storeu_ps(lanes + 8 * i, acc[i]);
}

// Whether this CPU runs the FMA kernel of `Width` floats.
template <int Width>
inline bool cpu_has_fma_width() {
  if constexpr (Width == 16)
    return __builtin_cpu_supports("avx512f");
  else
    return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
}

template <int Width>
inline double fma_gflops_one_thread(long iters) {
  float lanes[12 * 16];
  const auto a = std::chrono::steady_clock::now();
  if constexpr (Width == 16)
    fma_chains_avx512(iters, lanes);
  else
    fma_chains_avx2(iters, lanes);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
  float sink = 0;  // used, so the chains are not optimised away
  for (int i = 0; i < 12 * Width; ++i) sink += lanes[i];
  volatile float keep = sink;
  (void)keep;
  return 12.0 * Width * 2.0 * static_cast<double>(iters) / s * 1e-9;
}

// Sum over `threads` threads running the FMA loop at once; 0 where the CPU lacks the ISA.
template <int Width>
inline double fma_peak_gflops(int threads, long iters = 10'000'000, int reps = 15) {
  if (!cpu_has_fma_width<Width>()) return 0;
  std::vector<double> g(static_cast<std::size_t>(threads));  // best of `reps` short runs
  double best = 0;
  for (int rep = 0; rep < reps; ++rep) {
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t)
      pool.emplace_back([&, t] { g[static_cast<std::size_t>(t)] = fma_gflops_one_thread<Width>(iters); });
    for (auto& th : pool) th.join();
    double sum = 0;
    for (double v : g) sum += v;
    best = std::max(best, sum);
  }
  return best;
}

}  // namespace aben::bench
