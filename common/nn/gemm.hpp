#pragma once
// The one matrix-product entry point of the layers:
//   C = alpha * op(A) * op(B) + beta * C     (column-major, op = identity or transpose)
// dispatched per shape to the faster backend on this machine (see docs/performance.md,
// "Neural-network core"): OpenBLAS (cblas_sgemm / cblas_dgemm, its own thread pool, 2 threads)
// or Eigen's own product kernels. The BLAS path calls cblas directly, so it does not depend on
// EIGEN_USE_BLAS; the Eigen path is Eigen's product (itself BLAS when EIGEN_USE_BLAS is set).
#include "nn/tensor.hpp"

namespace aben::nn {

enum class GemmBackend { kAuto, kBlas, kEigen };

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
