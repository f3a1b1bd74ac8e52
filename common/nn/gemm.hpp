#pragma once
// The one matrix-product entry point of the layers:
//   C = alpha * op(A) * op(B) + beta * C     (column-major, op = identity or transpose)
// dispatched per shape to the faster backend on this machine (see docs/performance.md,
// "Neural-network core"): OpenBLAS (cblas_sgemm / cblas_dgemm, its own thread pool, 2 threads)
// or Eigen's own product kernels. The BLAS path calls cblas directly, so it does not depend on
// EIGEN_USE_BLAS; the Eigen path is Eigen's product (itself BLAS when EIGEN_USE_BLAS is set).
#include "aben/nn/tensor.hpp"

namespace aben::nn {

enum class GemmBackend {
  kAuto,        // the measured per-shape choice (see gemm.cpp, choose_backend)
  kBlas,        // cblas_sgemm / cblas_dgemm, OpenBLAS's own threads
  kEigen,       // Eigen's product, one thread
  kEigenSplit,  // Eigen's product on both cores: C cut in two halves, one on a helper thread
};

// True when this build's Eigen products use Eigen's own kernels (EIGEN_USE_BLAS not defined,
// CMake option ABEN_EIGEN_USE_BLAS=OFF); otherwise kEigen / kEigenSplit are OpenBLAS too.
bool eigen_kernels_are_native();
// True when kAuto uses Eigen's kernels for every product on this machine: only where they were
// compiled for AVX-512 and the CPU has it; otherwise OpenBLAS, whose kernels follow the CPU at
// run time, takes every product but the matrix-vector ones (one row or one column).
// ABEN_GEMM=eigen|openblas overrides the choice; it is logged once to stderr.
bool eigen_kernels_chosen();
const char* gemm_backend_name(GemmBackend backend);
// The backend kAuto picks for C (m x n) = op(A) (m x k) op(B) (k x n).
GemmBackend choose_backend(Index m, Index n, Index k);

// Process-wide backend choice (benchmarks and tests switch it; layers use kAuto by default).
void set_gemm_backend(GemmBackend backend);
GemmBackend gemm_backend();
// Threads OpenBLAS may use (default: every core).
void set_gemm_threads(int threads);
int gemm_threads();

// C must already have the result's shape; throws std::invalid_argument on any mismatch.
template <typename T>
void gemm(const ConstMatRef<T>& a, bool trans_a, const ConstMatRef<T>& b, bool trans_b, MatRef<T> c,
          T alpha = T(1), T beta = T(0));

// Convenience: returns op(A) * op(B) as a new matrix.
template <typename T>
Mat<T> matmul(const ConstMatRef<T>& a, bool trans_a, const ConstMatRef<T>& b, bool trans_b);

}  // namespace aben::nn
