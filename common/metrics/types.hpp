#pragma once
// The items every scorer works on.
#include <string>
#include <vector>

namespace aben::metrics {

// One generated instruction with its human references, as read from files.
struct CaptionItem {
  std::string id;
  std::string candidate;
  std::vector<std::string> references;  // at least one
};

// The same item after tokenisation (tokenizer.hpp).
struct TokenizedItem {
  std::vector<std::string> candidate;
  std::vector<std::vector<std::string>> references;
};

TokenizedItem tokenize_item(const CaptionItem& item);

// A metric over a corpus: the corpus value and one value per item, in item order.
struct MetricScores {
  double corpus = 0.0;
  std::vector<double> per_item;
};

}  // namespace aben::metrics
