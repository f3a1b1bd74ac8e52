// GEMM at the shapes ABEN uses: OpenBLAS (cblas_sgemm, 1 and 2 threads) against Eigen's own
// product kernels built with -march=native (this target is compiled WITHOUT EIGEN_USE_BLAS and
// does not link aben_nn, so no Eigen product here is routed to BLAS), Eigen single-threaded and
// with 2 OpenMP threads. Prints one JSON document: per shape the time per call, GFLOP/s and the
// ratio to OpenBLAS 2 threads measured in the same run, plus the measured FMA peak.
//
//   OPENBLAS_CORETYPE=Haswell build-nn/bin/nn_gemm_backends_bench [--quick]
#ifdef EIGEN_USE_BLAS
#error "this benchmark measures Eigen's own kernels: it must be compiled without EIGEN_USE_BLAS"
#endif

#include <cblas.h>
#include <omp.h>

#include <Eigen/Core>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "aben/util/worker_pair.hpp"
#include "bench_util.hpp"
#include "fma_peak.hpp"

namespace {

using MatF = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic>;

struct Shape {
  const char* name;
  int m, n, k;
  bool ta, tb;  // C (m x n) = op(A) (m x k) * op(B) (k x n)
};

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  const double min_s = quick ? 0.05 : 0.4;
  const int B = 32, E = 768;
  const Shape shapes[] = {
      {"lstm_gates_H256 4H x (E+H) x B", 4 * 256, B, E + 256, false, false},
      {"lstm_gates_H768 4H x (E+H) x B", 4 * 768, B, E + 768, false, false},
      {"lstm_dW_H768 4H x B x (E+H) (dG xh^T)", 4 * 768, E + 768, B, false, true},
      {"lstm_dx_H768 (E+H) x 4H x B (W^T dG)", E + 768, B, 4 * 768, true, false},
      {"lstm_seq_input_H768 4H x E x (20*B)", 4 * 768, 20 * B, E, false, false},
      {"conv3x3_C128 C x 9C x (49*B)", 128, 49 * B, 9 * 128, false, false},
      {"conv3x3_C512 C x 9C x (49*B)", 512, 49 * B, 9 * 512, false, false},
      {"conv3x3_C512_dW C x (49*B) x 9C (dY cols^T)", 512, 9 * 512, 49 * B, false, true},
      {"conv1x1_C512 C x C x (49*B)", 512, 49 * B, 512, false, false},
      {"vocab_V1000 V x H x B", 1000, B, 768, false, false},
  };
  nlohmann::json out;
  out["benchmark"] = "nn_gemm_backends";
  const char* core = std::getenv("OPENBLAS_CORETYPE");
  out["openblas_coretype"] = core ? core : "";
  out["openblas_config"] = openblas_get_config();
  out["eigen_simd"] = Eigen::SimdInstructionSetsInUse();
  out["eigen_openmp_max_threads"] = omp_get_max_threads();
  out["load_average_1min_at_start"] = aben::bench::load_average();
  const int peak_reps = quick ? 3 : 15;
  const double peak512 = aben::bench::fma_peak_gflops<16>(2, 10'000'000, peak_reps);
  const double peak256 = aben::bench::fma_peak_gflops<8>(2, 10'000'000, peak_reps);
  out["peak_gflops_1thread_avx512_fma"] = aben::bench::fma_peak_gflops<16>(1, 10'000'000, peak_reps);
  out["peak_gflops_2threads_avx512_fma"] = peak512;
  out["peak_gflops_2threads_avx2_fma"] = peak256;
  // The widest FMA this CPU has (0 for an ISA it lacks): the peak a GEMM can reach here.
  const double peak = std::max(peak512, peak256);
  out["peak_gflops_2threads"] = peak;

  aben::util::WorkerPair pair;
  for (const Shape& s : shapes) {
    const double flops = 2.0 * s.m * s.n * s.k;
    MatF a = MatF::Random(s.ta ? s.k : s.m, s.ta ? s.m : s.k);
    MatF b = MatF::Random(s.tb ? s.n : s.k, s.tb ? s.k : s.n);
    MatF c = MatF::Zero(s.m, s.n);
    auto blas = [&] {
      cblas_sgemm(CblasColMajor, s.ta ? CblasTrans : CblasNoTrans, s.tb ? CblasTrans : CblasNoTrans, s.m, s.n,
                  s.k, 1.0f, a.data(), static_cast<int>(a.rows()), b.data(), static_cast<int>(b.rows()), 0.0f,
                  c.data(), s.m);
    };
    auto eigen = [&] {
      if (!s.ta && !s.tb)
        c.noalias() = a * b;
      else if (s.ta && !s.tb)
        c.noalias() = a.transpose() * b;
      else if (!s.ta && s.tb)
        c.noalias() = a * b.transpose();
      else
        c.noalias() = a.transpose() * b.transpose();
    };
    // Eigen's single-threaded kernel on both cores: C split in two halves (columns when n is the
    // larger side, else rows), one on a persistent helper thread (util/worker_pair.hpp).
    auto eigen_split = [&] {
      if (s.n >= s.m) {
        const int n0 = s.n / 2;
        auto half = [&](int c0, int nc) {
          if (!s.tb)
            c.middleCols(c0, nc).noalias() = (s.ta ? MatF(a.transpose()) : a) * b.middleCols(c0, nc);
          else
            c.middleCols(c0, nc).noalias() = a * b.middleRows(c0, nc).transpose();
        };
        pair.run([&] { half(0, n0); }, [&] { half(n0, s.n - n0); });
      } else {
        const int m0 = s.m / 2;
        auto half = [&](int r0, int nr) {
          if (!s.ta) {
            if (!s.tb)
              c.middleRows(r0, nr).noalias() = a.middleRows(r0, nr) * b;
            else
              c.middleRows(r0, nr).noalias() = a.middleRows(r0, nr) * b.transpose();
          } else {
            c.middleRows(r0, nr).noalias() = a.middleCols(r0, nr).transpose() * b;
          }
        };
        pair.run([&] { half(0, m0); }, [&] { half(m0, s.m - m0); });
      }
    };
    nlohmann::json row;
    row["shape"] = s.name;
    row["m"] = s.m;
    row["n"] = s.n;
    row["k"] = s.k;
    // Rounds alternate the four variants so slow phases of the shared machine hit all of them.
    double t_blas2 = 1e30, t_blas1 = 1e30, t_eig1 = 1e30, t_eig2 = 1e30, t_split = 1e30;
    for (int round = 0; round < 5; ++round) {
      openblas_set_num_threads(2);
      t_blas2 = std::min(t_blas2, aben::bench::time_call(blas, min_s / 5).best);
      openblas_set_num_threads(1);
      t_blas1 = std::min(t_blas1, aben::bench::time_call(blas, min_s / 5).best);
      openblas_set_num_threads(2);
      Eigen::setNbThreads(1);
      t_eig1 = std::min(t_eig1, aben::bench::time_call(eigen, min_s / 5).best);
      Eigen::setNbThreads(2);
      t_eig2 = std::min(t_eig2, aben::bench::time_call(eigen, min_s / 5).best);
      Eigen::setNbThreads(1);
      t_split = std::min(t_split, aben::bench::time_call(eigen_split, min_s / 5).best);
    }
    auto entry = [&](double t) {
      return nlohmann::json{{"best_ms", t * 1e3},
                            {"gflops", flops / t * 1e-9},
                            {"vs_openblas_2t", t_blas2 / t},
                            {"share_of_peak", peak > 0 ? flops / t * 1e-9 / peak : 0.0}};
    };
    row["openblas_2t"] = entry(t_blas2);
    row["openblas_1t"] = entry(t_blas1);
    row["eigen_1t"] = entry(t_eig1);
    row["eigen_2t_openmp"] = entry(t_eig2);
    row["eigen_2t_split"] = entry(t_split);
    out["shapes"].push_back(row);
    std::fprintf(stderr,
                 "%-46s blas2 %6.1f blas1 %6.1f eigen1 %6.1f eigen2omp %6.1f eigen2split %6.1f GFLOP/s\n",
                 s.name, flops / t_blas2 * 1e-9, flops / t_blas1 * 1e-9, flops / t_eig1 * 1e-9,
                 flops / t_eig2 * 1e-9, flops / t_split * 1e-9);
  }
  out["load_average_1min_at_end"] = aben::bench::load_average();
  std::cout << out.dump(2) << std::endl;
  return 0;
}
