#include "aben/text/skipgram.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "aben/util/progress.hpp"

namespace aben::text {
namespace {

// splitmix64: a small, fast generator whose output is fixed by the seed on every platform.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
  std::uint64_t below(std::uint64_t n) { return next() % n; }

 private:
  std::uint64_t state_;
};

void check_options(const SkipGramOptions& o, int vocab_size) {
  auto need = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("train_skipgram: " + what);
  };
  need(vocab_size >= 1, "vocab_size must be >= 1, got " + std::to_string(vocab_size));
  need(o.dim >= 1, "dim must be >= 1, got " + std::to_string(o.dim));
  need(o.window >= 1, "window must be >= 1, got " + std::to_string(o.window));
  need(o.negatives >= 1, "negatives must be >= 1, got " + std::to_string(o.negatives));
  need(o.epochs >= 0, "epochs must be >= 0, got " + std::to_string(o.epochs));
  need(o.learning_rate > 0 && std::isfinite(o.learning_rate), "learning_rate must be positive");
  need(o.subsample >= 0, "subsample must be >= 0");
}

}  // namespace

Eigen::MatrixXf train_skipgram(const std::vector<std::vector<int>>& sentences, int vocab_size,
                               const SkipGramOptions& o) {
  check_options(o, vocab_size);
  const auto V = static_cast<std::size_t>(vocab_size);
  std::vector<std::int64_t> counts(V, 0);
  std::int64_t total = 0;
  for (std::size_t s = 0; s < sentences.size(); ++s)
    for (int id : sentences[s]) {
      if (id < 0 || id >= vocab_size)
        throw std::invalid_argument("train_skipgram: sentence " + std::to_string(s) + " has token id " +
                                    std::to_string(id) + " outside [0, " + std::to_string(vocab_size) + ")");
      ++counts[static_cast<std::size_t>(id)];
      ++total;
    }

  Rng rng(o.seed);
  Eigen::MatrixXf w_in(o.dim, vocab_size);                           // (dim, V) input vectors: the embeddings
  Eigen::MatrixXf w_out = Eigen::MatrixXf::Zero(o.dim, vocab_size);  // (dim, V) output vectors
  const float init = 0.5f / static_cast<float>(o.dim);
  for (Eigen::Index i = 0; i < w_in.size(); ++i)
    w_in.data()[i] = static_cast<float>((rng.uniform() * 2 - 1) * init);
  if (total == 0 || o.epochs == 0) return w_in;

  // Negative sampling from unigram^0.75, by binary search on the cumulative distribution.
  std::vector<double> cumulative(V);
  double acc = 0;
  for (std::size_t i = 0; i < V; ++i) cumulative[i] = acc += std::pow(static_cast<double>(counts[i]), 0.75);
  auto sample_negative = [&] {
    const double u = rng.uniform() * acc;
    const auto it = std::upper_bound(cumulative.begin(), cumulative.end(), u);
    return static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(it - cumulative.begin()), V - 1));
  };
  // Probability of keeping an occurrence of each word (word2vec's subsampling).
  std::vector<double> keep(V, 1.0);
  if (o.subsample > 0) {
    const double t = o.subsample * static_cast<double>(total);
    for (std::size_t i = 0; i < V; ++i)
      if (counts[i] > 0) {
        const double f = static_cast<double>(counts[i]);
        keep[i] = std::min(1.0, (std::sqrt(f / t) + 1) * t / f);
      }
  }

  const double steps = static_cast<double>(total) * o.epochs;
  double processed = 0;
  Eigen::VectorXf grad_in(o.dim);  // (dim) accumulated gradient of one input vector
  std::optional<ProgressBar> bar;
  if (o.show_progress)
    bar.emplace("skip-gram",
                static_cast<std::int64_t>(o.epochs) * static_cast<std::int64_t>(sentences.size()));
  std::vector<int> kept;
  for (int epoch = 0; epoch < o.epochs; ++epoch) {
    for (const std::vector<int>& sentence : sentences) {
      kept.clear();
      for (int id : sentence)
        if (keep[static_cast<std::size_t>(id)] >= 1.0 || rng.uniform() < keep[static_cast<std::size_t>(id)])
          kept.push_back(id);
      const float alpha = static_cast<float>(o.learning_rate * std::max(1e-4, 1.0 - processed / (steps + 1)));
      processed += static_cast<double>(sentence.size());
      const int n = static_cast<int>(kept.size());
      for (int i = 0; i < n; ++i) {
        const int centre = kept[static_cast<std::size_t>(i)];
        const int b = 1 + static_cast<int>(rng.below(static_cast<std::uint64_t>(o.window)));
        for (int j = std::max(0, i - b); j <= std::min(n - 1, i + b); ++j) {
          if (j == i) continue;
          const int context = kept[static_cast<std::size_t>(j)];
          auto v_in = w_in.col(context);
          grad_in.setZero();
          for (int d = 0; d <= o.negatives; ++d) {
            int target = centre;
            float label = 1;
            if (d > 0) {
              target = sample_negative();
              if (target == centre) continue;
              label = 0;
            }
            auto v_out = w_out.col(target);
            const float f = v_in.dot(v_out);
            float g;
            if (f > 6)
              g = (label - 1) * alpha;
            else if (f < -6)
              g = label * alpha;
            else
              g = (label - 1.0f / (1.0f + std::exp(-f))) * alpha;
            grad_in.noalias() += g * v_out;
            v_out.noalias() += g * v_in;
          }
          v_in.noalias() += grad_in;
        }
      }
      if (bar) bar->advance(1);
    }
  }
  if (bar) bar->finish();
  return w_in;
}

Eigen::MatrixXf train_skipgram(const std::vector<std::vector<int>>& sentences, int vocab_size, int dim,
                               int window, int negatives, int epochs, std::uint64_t seed) {
  SkipGramOptions o;
  o.dim = dim;
  o.window = window;
  o.negatives = negatives;
  o.epochs = epochs;
  o.seed = seed;
  return train_skipgram(sentences, vocab_size, o);
}

Eigen::MatrixXf train_skipgram(const WordTokenizer& tokenizer, const std::vector<std::string>& sentences,
                               const SkipGramOptions& options) {
  std::vector<std::vector<int>> ids;
  ids.reserve(sentences.size());
  for (const std::string& s : sentences) {
    std::vector<int> e{tokenizer.special().bos()};
    for (int id : tokenizer.encode(s)) e.push_back(id);
    e.push_back(tokenizer.special().eos());
    ids.push_back(std::move(e));
  }
  return train_skipgram(ids, tokenizer.vocab().size(), options);
}

float embedding_cosine(const Eigen::MatrixXf& embeddings, int a, int b) {
  if (a < 0 || b < 0 || a >= embeddings.cols() || b >= embeddings.cols())
    throw std::out_of_range("embedding_cosine: ids " + std::to_string(a) + ", " + std::to_string(b) +
                            " outside [0, " + std::to_string(embeddings.cols()) + ")");
  const float na = embeddings.col(a).norm(), nb = embeddings.col(b).norm();
  if (na == 0 || nb == 0) return 0;
  return embeddings.col(a).dot(embeddings.col(b)) / (na * nb);
}

}  // namespace aben::text
