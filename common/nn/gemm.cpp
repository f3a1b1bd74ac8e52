#include "aben/nn/gemm.hpp"

#include <cblas.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "aben/nn/bf16.hpp"
#include "aben/util/enum_names.hpp"
#include "aben/util/worker_pair.hpp"

namespace aben::nn {
namespace {

std::atomic<GemmBackend> g_backend{GemmBackend::kAuto};

#ifdef EIGEN_USE_BLAS
constexpr bool kEigenNative = false;
#else
constexpr bool kEigenNative = true;
#endif

// Products below this many flops are not worth waking the helper thread for.
constexpr double kSplitMinFlops = 4e6;
// Matrix-vector products (greedy decoding of one sample) are memory-bound: Eigen streams the
// weights faster than OpenBLAS on the AVX2 machine (docs/performance.md), so they stay on Eigen
// even where OpenBLAS wins. One core does not saturate the memory bus: from ~1 MB of weights on,
// a matrix-vector product is split over both cores (rows of C; each row is summed as on one core,
// so the result is the same bit for bit).
constexpr Index kNarrowMaxSide = 1;
constexpr double kNarrowSplitMinFlops = 5e5;
// Skinny products (decoding one sample: the VAB's convolutions over the 3x3 map, n = 9, the LAB's
// over the context, n = 10; beam 5: n = 5) also go to Eigen, split over both cores from
// kSplitMinFlops: OpenBLAS packs the whole weight matrix for the few columns. Training's products
// (n >= batch 32) stay on OpenBLAS.
constexpr Index kSkinnyMaxSide = 16;
// Row halves start on a multiple of this, so both halves keep Eigen's packet path for every row.
constexpr Index kSplitRowAlign = 16;

util::WorkerPair& worker_pair() {
  static util::WorkerPair pair;
  return pair;
}

void blas_gemm(bool ta, bool tb, int m, int n, int k, float alpha, const float* a, int lda, const float* b,
               int ldb, float beta, float* c, int ldc) {
  cblas_sgemm(CblasColMajor, ta ? CblasTrans : CblasNoTrans, tb ? CblasTrans : CblasNoTrans, m, n, k, alpha,
              a, lda, b, ldb, beta, c, ldc);
}
void blas_gemm(bool ta, bool tb, int m, int n, int k, double alpha, const double* a, int lda, const double* b,
               int ldb, double beta, double* c, int ldc) {
  cblas_dgemm(CblasColMajor, ta ? CblasTrans : CblasNoTrans, tb ? CblasTrans : CblasNoTrans, m, n, k, alpha,
              a, lda, b, ldb, beta, c, ldc);
}

template <typename T>
void eigen_gemm(const ConstMatRef<T>& a, bool ta, const ConstMatRef<T>& b, bool tb, MatRef<T>& c, T alpha,
                T beta);

template <typename T>
void eigen_gemm_split(const ConstMatRef<T>& a, bool ta, const ConstMatRef<T>& b, bool tb, MatRef<T>& c,
                      T alpha, T beta) {
  const Index m = c.rows(), n = c.cols();
  std::function<void()> first, second;
  if (n >= m) {  // split the columns of C: columns of op(B)
    const Index n0 = n / 2;
    auto half = [&](Index c0, Index nc) {
      const ConstMatRef<T> bh =
          tb ? ConstMatRef<T>(b.middleRows(c0, nc)) : ConstMatRef<T>(b.middleCols(c0, nc));
      MatRef<T> ch = c.middleCols(c0, nc);
      eigen_gemm<T>(a, ta, bh, tb, ch, alpha, beta);
    };
    first = [half, n0] { half(0, n0); };  // `half` by value: it goes out of scope below
    second = [half, n0, n] { half(n0, n - n0); };
  } else {  // split the rows of C: rows of op(A)
    const Index m0 = n == 1 && m >= 2 * kSplitRowAlign ? m / 2 / kSplitRowAlign * kSplitRowAlign : m / 2;
    auto half = [&](Index r0, Index nr) {
      const ConstMatRef<T> ah =
          ta ? ConstMatRef<T>(a.middleCols(r0, nr)) : ConstMatRef<T>(a.middleRows(r0, nr));
      MatRef<T> ch = c.middleRows(r0, nr);
      eigen_gemm<T>(ah, ta, b, tb, ch, alpha, beta);
    };
    first = [half, m0] { half(0, m0); };
    second = [half, m0, m] { half(m0, m - m0); };
  }
  if (!worker_pair().try_run(first, second)) {  // helper busy (another thread's gemm): run here
    first();
    second();
  }
}

// C = alpha * A * B + beta * C from A's bf16 copy, split over both cores (tiles of rows of C)
// from the size where a matrix-vector product is.
void bf16_gemm(const Bf16Matrix& a, const ConstMatRef<float>& b, MatRef<float>& c, float alpha, float beta) {
  const Index tiles = a.tiles();
  const double flops =
      2.0 * static_cast<double>(a.rows()) * static_cast<double>(a.cols()) * static_cast<double>(b.cols());
  if (tiles < 2 || flops < kNarrowSplitMinFlops) return bf16_gemm_tiles(a, b, c, alpha, beta, 0, tiles);
  const Index half = tiles / 2;
  std::function<void()> first = [&] { bf16_gemm_tiles(a, b, c, alpha, beta, 0, half); };
  std::function<void()> second = [&] { bf16_gemm_tiles(a, b, c, alpha, beta, half, tiles); };
  if (!worker_pair().try_run(first, second)) {
    first();
    second();
  }
}

template <typename T>
void eigen_gemm(const ConstMatRef<T>& a, bool ta, const ConstMatRef<T>& b, bool tb, MatRef<T>& c, T alpha,
                T beta) {
  if (beta == T(0)) {
    if (!ta && !tb)
      c.noalias() = alpha * a * b;
    else if (ta && !tb)
      c.noalias() = alpha * a.transpose() * b;
    else if (!ta && tb)
      c.noalias() = alpha * a * b.transpose();
    else
      c.noalias() = alpha * a.transpose() * b.transpose();
    return;
  }
  if (beta != T(1)) c *= beta;
  if (!ta && !tb)
    c.noalias() += alpha * a * b;
  else if (ta && !tb)
    c.noalias() += alpha * a.transpose() * b;
  else if (!ta && tb)
    c.noalias() += alpha * a * b.transpose();
  else
    c.noalias() += alpha * a.transpose() * b.transpose();
}

}  // namespace

bool eigen_kernels_are_native() { return kEigenNative; }

const char* gemm_backend_name(GemmBackend backend) {
  static constexpr const char* kNames[] = {"auto", "openblas", kEigenNative ? "eigen" : "eigen(openblas)",
                                           kEigenNative ? "eigen-split" : "eigen-split(openblas)"};
  static_assert(std::size(kNames) == static_cast<std::size_t>(GemmBackend::kEigenSplit) + 1);
  return util::enum_name(backend, kNames);
}

namespace {

// Eigen's kernels are fixed at compile time; OpenBLAS (Debian's is DYNAMIC_ARCH) picks its
// kernels for the CPU it runs on. Measured in benchmarks/nn (docs/performance.md): Eigen's own
// kernels win only where they were compiled for AVX-512 and run on it; on the AVX2 machine
// OpenBLAS won 9 of 10 GEMM shapes, and portable builds give Eigen only SSE2.
bool eigen_wins_on_this_machine() {
#if defined(__AVX512F__)
  return kEigenNative && __builtin_cpu_supports("avx512f");
#else
  return false;
#endif
}

// How kAuto splits the products between the backends, decided once per process.
enum class GemmPolicy {
  kEigen,              // every product on Eigen (one thread, or split over both cores)
  kOpenBlas,           // every product on OpenBLAS
  kOpenBlasButNarrow,  // OpenBLAS, but skinny products (decoding) on Eigen
};

// The machine's policy; ABEN_GEMM=eigen|openblas forces one backend for every product. Logged
// once to stderr.
GemmPolicy gemm_policy() {
  static const GemmPolicy policy = [] {
    GemmPolicy p = eigen_wins_on_this_machine() ? GemmPolicy::kEigen
                   : kEigenNative               ? GemmPolicy::kOpenBlasButNarrow
                                                : GemmPolicy::kOpenBlas;
    const char* why = kEigenNative ? "this CPU and build" : "EIGEN_USE_BLAS";
    if (const char* env = std::getenv("ABEN_GEMM"); env && *env) {
      const std::string v = env;
      if (v == "eigen")
        p = kEigenNative ? GemmPolicy::kEigen : GemmPolicy::kOpenBlas;
      else if (v == "openblas")
        p = GemmPolicy::kOpenBlas;
      else
        throw std::invalid_argument("ABEN_GEMM=\"" + v + "\": expected eigen or openblas");
      why = "ABEN_GEMM";
    }
    const char* what = p == GemmPolicy::kEigen      ? "Eigen's kernels"
                       : p == GemmPolicy::kOpenBlas ? "OpenBLAS"
                                                    : "OpenBLAS, skinny ones (decoding) Eigen";
    std::fprintf(stderr, "aben: matrix products use %s (%s)\n", what, why);
    return p;
  }();
  return policy;
}

}  // namespace

bool eigen_kernels_chosen() { return gemm_policy() == GemmPolicy::kEigen; }

GemmBackend choose_backend(Index m, Index n, Index k) {
  switch (gemm_policy()) {
    case GemmPolicy::kOpenBlas:
      return GemmBackend::kBlas;
    case GemmPolicy::kOpenBlasButNarrow:
      if (std::min(m, n) > kSkinnyMaxSide) return GemmBackend::kBlas;
      break;
    case GemmPolicy::kEigen:
      break;
  }
  const double flops = 2.0 * static_cast<double>(m) * static_cast<double>(n) * static_cast<double>(k);
  const double split_min = std::min(m, n) <= kNarrowMaxSide ? kNarrowSplitMinFlops : kSplitMinFlops;
  return flops >= split_min ? GemmBackend::kEigenSplit : GemmBackend::kEigen;
}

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
    throw std::invalid_argument("gemm: op(A) is (" + std::to_string(m) + ", " + std::to_string(k) +
                                "), op(B) is (" + std::to_string(kb) + ", " + std::to_string(n) + "), C is " +
                                shape_of(c));
  }
  if (m == 0 || n == 0) return;
  if (k == 0) {
    if (beta == T(0))
      c.setZero();
    else
      c *= beta;
    return;
  }
  if constexpr (std::is_same_v<T, float>) {  // decoding with bf16 weights (nn/bf16.hpp)
    if (const Bf16Weights* weights = active_bf16_weights();
        weights && !trans_a && !trans_b && n <= kBf16MaxColumns)
      if (const Bf16Matrix* packed = weights->find(a)) return bf16_gemm(*packed, b, c, alpha, beta);
  }
  GemmBackend backend = g_backend.load();
  if (backend == GemmBackend::kAuto) backend = choose_backend(m, n, k);
  if (backend == GemmBackend::kEigenSplit && (m < 2 && n < 2)) backend = GemmBackend::kEigen;
  if (backend == GemmBackend::kBlas) {
    blas_gemm(trans_a, trans_b, static_cast<int>(m), static_cast<int>(n), static_cast<int>(k), alpha,
              a.data(), static_cast<int>(std::max<Index>(1, a.outerStride())), b.data(),
              static_cast<int>(std::max<Index>(1, b.outerStride())), beta, c.data(),
              static_cast<int>(std::max<Index>(1, c.outerStride())));
  } else if (backend == GemmBackend::kEigenSplit) {
    eigen_gemm_split<T>(a, trans_a, b, trans_b, c, alpha, beta);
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

template void gemm<float>(const ConstMatRef<float>&, bool, const ConstMatRef<float>&, bool, MatRef<float>,
                          float, float);
template void gemm<double>(const ConstMatRef<double>&, bool, const ConstMatRef<double>&, bool, MatRef<double>,
                           double, double);
template Mat<float> matmul<float>(const ConstMatRef<float>&, bool, const ConstMatRef<float>&, bool);
template Mat<double> matmul<double>(const ConstMatRef<double>&, bool, const ConstMatRef<double>&, bool);

}  // namespace aben::nn
