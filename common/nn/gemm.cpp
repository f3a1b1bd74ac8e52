#include "nn/gemm.hpp"

#include <cblas.h>

#include <atomic>
#include <string>

namespace aben::nn {
namespace {

std::atomic<GemmBackend> g_backend{GemmBackend::kAuto};

// Measured in benchmarks/nn (docs/performance.md): OpenBLAS's 2-thread kernels win at every
// shape the model uses, so kAuto means BLAS. Kept as one function so a measured crossover can
// be added in one place.
bool use_blas(Index /*m*/, Index /*n*/, Index /*k*/) { return true; }

void blas_gemm(bool ta, bool tb, int m, int n, int k, float alpha, const float* a, int lda, const float* b,
               int ldb, float beta, float* c, int ldc) {
  cblas_sgemm(CblasColMajor, ta ? CblasTrans : CblasNoTrans, tb ? CblasTrans : CblasNoTrans, m, n, k, alpha, a, lda,
              b, ldb, beta, c, ldc);
}
void blas_gemm(bool ta, bool tb, int m, int n, int k, double alpha, const double* a, int lda, const double* b,
               int ldb, double beta, double* c, int ldc) {
  cblas_dgemm(CblasColMajor, ta ? CblasTrans : CblasNoTrans, tb ? CblasTrans : CblasNoTrans, m, n, k, alpha, a, lda,
              b, ldb, beta, c, ldc);
}

template <typename T>
void eigen_gemm(const ConstMatRef<T>& a, bool ta, const ConstMatRef<T>& b, bool tb, MatRef<T>& c, T alpha, T beta) {
  if (beta == T(0)) {
    if (!ta && !tb) c.noalias() = alpha * a * b;
    else if (ta && !tb) c.noalias() = alpha * a.transpose() * b;
    else if (!ta && tb) c.noalias() = alpha * a * b.transpose();
    else c.noalias() = alpha * a.transpose() * b.transpose();
    return;
  }
  if (beta != T(1)) c *= beta;
  if (!ta && !tb) c.noalias() += alpha * a * b;
  else if (ta && !tb) c.noalias() += alpha * a.transpose() * b;
  else if (!ta && tb) c.noalias() += alpha * a * b.transpose();
  else c.noalias() += alpha * a.transpose() * b.transpose();
}

}  // namespace

void set_gemm_backend(GemmBackend backend) { g_backend.store(backend); }
GemmBackend gemm_backend() { return g_backend.load(); }
void set_gemm_threads(int threads) { openblas_set_num_threads(threads); }
int gemm_threads() { return openblas_get_num_threads(); }

template <typename T>
void gemm(const ConstMatRef<T>& a, bool trans_a, const ConstMatRef<T>& b, bool trans_b, MatRef<T> c, T alpha,
          T beta) {
  const Index m = trans_a ? a.cols() : a.rows();
  const Index k = trans_a ? a.rows() : a.cols();
  const Index kb = trans_b ? b.cols() : b.rows();
  const Index n = trans_b ? b.rows() : b.cols();
  if (k != kb || c.rows() != m || c.cols() != n) {
    throw std::invalid_argument("gemm: op(A) is (" + std::to_string(m) + ", " + std::to_string(k) + "), op(B) is (" +
                                std::to_string(kb) + ", " + std::to_string(n) + "), C is " + shape_of(c));
  }
  if (m == 0 || n == 0) return;
  if (k == 0) {
    if (beta == T(0)) c.setZero();
    else c *= beta;
    return;
  }
  const GemmBackend backend = g_backend.load();
  const bool blas = backend == GemmBackend::kBlas || (backend == GemmBackend::kAuto && use_blas(m, n, k));
  if (blas) {
    blas_gemm(trans_a, trans_b, static_cast<int>(m), static_cast<int>(n), static_cast<int>(k), alpha, a.data(),
              static_cast<int>(std::max<Index>(1, a.outerStride())), b.data(),
              static_cast<int>(std::max<Index>(1, b.outerStride())), beta, c.data(),
              static_cast<int>(std::max<Index>(1, c.outerStride())));
  } else {
    eigen_gemm<T>(a, trans_a, b, trans_b, c, alpha, beta);
  }
}

template <typename T>
Mat<T> matmul(const ConstMatRef<T>& a, bool trans_a, const ConstMatRef<T>& b, bool trans_b) {
  Mat<T> c(trans_a ? a.cols() : a.rows(), trans_b ? b.rows() : b.cols());
  gemm<T>(a, trans_a, b, trans_b, c);
  return c;
}

template void gemm<float>(const ConstMatRef<float>&, bool, const ConstMatRef<float>&, bool, MatRef<float>, float,
                          float);
template void gemm<double>(const ConstMatRef<double>&, bool, const ConstMatRef<double>&, bool, MatRef<double>,
                           double, double);
template Mat<float> matmul<float>(const ConstMatRef<float>&, bool, const ConstMatRef<float>&, bool);
template Mat<double> matmul<double>(const ConstMatRef<double>&, bool, const ConstMatRef<double>&, bool);

}  // namespace aben::nn
