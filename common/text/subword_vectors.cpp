#include "aben/text/subword_vectors.hpp"

#include <algorithm>
#include <optional>
#include <stdexcept>

#include "aben/util/progress.hpp"

namespace aben::text {

SubwordVectors train_subword_vectors(const FullTokenizer& tokenizer,
                                     const std::vector<std::string>& sentences,
                                     const SkipGramOptions& options) {
  const SpecialIds special = special_ids(tokenizer.vocab());
  SubwordVectors out;
  std::vector<std::vector<int>> ids;
  ids.reserve(sentences.size());
  std::optional<ProgressBar> bar;
  if (options.show_progress) bar.emplace("tokenize", static_cast<std::int64_t>(sentences.size()));
  out.occurs.assign(static_cast<std::size_t>(tokenizer.vocab().size()), false);
  for (const std::string& s : sentences) {
    std::vector<int> e = tokenizer.encode(s);
    if (bar) bar->advance(1);
    if (e.empty()) continue;
    e.insert(e.begin(), special.cls);
    e.push_back(special.sep);
    for (int id : e) out.occurs[static_cast<std::size_t>(id)] = true;
    out.tokens += static_cast<std::int64_t>(e.size());
    ids.push_back(std::move(e));
  }
  if (bar) bar->finish();
  out.sentences = static_cast<std::int64_t>(ids.size());
  out.covered = static_cast<int>(std::count(out.occurs.begin(), out.occurs.end(), true));
  out.vectors = train_skipgram(ids, tokenizer.vocab().size(), options);
  return out;
}

std::vector<std::pair<int, float>> nearest_neighbours(const Eigen::MatrixXf& embeddings, int id, int k,
                                                      const std::vector<bool>& skip) {
  const int n = static_cast<int>(embeddings.cols());
  if (id < 0 || id >= n)
    throw std::out_of_range("nearest_neighbours: id " + std::to_string(id) + " outside [0, " +
                            std::to_string(n) + ")");
  if (!skip.empty() && static_cast<int>(skip.size()) != n)
    throw std::invalid_argument("nearest_neighbours: skip has " + std::to_string(skip.size()) +
                                " entries for " + std::to_string(n) + " embeddings");
  const Eigen::VectorXf norms = embeddings.colwise().norm().transpose();              // (n)
  const Eigen::VectorXf dots = (embeddings.transpose() * embeddings.col(id)).eval();  // (n)
  std::vector<std::pair<int, float>> all;
  for (int j = 0; j < n; ++j) {
    if (j == id || (!skip.empty() && skip[static_cast<std::size_t>(j)])) continue;
    const float d = norms(j) * norms(id);
    all.emplace_back(j, d > 0 ? dots(j) / d : 0.0f);
  }
  const auto better = [](const auto& a, const auto& b) {
    return a.second != b.second ? a.second > b.second : a.first < b.first;
  };
  const std::size_t m = std::min<std::size_t>(all.size(), static_cast<std::size_t>(std::max(k, 0)));
  std::partial_sort(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(m), all.end(), better);
  all.resize(m);
  return all;
}

}  // namespace aben::text
