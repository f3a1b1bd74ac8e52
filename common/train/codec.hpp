#pragma once
// The text side of training: how reference sentences become target ids and generated ids become
// sentences again. A thin wrapper over common/text, choosing between
//   "wordpiece": text::FullTokenizer (a vocabulary learned on the training references, or BERT's
//                vocab.txt) -- the paper's subword tokens;
//   "word":      text::WordTokenizer (whole words, for the ablation with skip-gram embeddings).
// The kind and the vocabulary travel in the model file (vocabulary + extra["tokenizer"]).
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "aben/text/tokenizer.hpp"
#include "aben/text/vocab.hpp"
#include "aben/text/word_vocab.hpp"

namespace aben::train {

class SentenceCodec {
 public:
  enum class Kind { kWordPiece, kWord };

  SentenceCodec(Kind kind, text::Vocabulary vocab, bool lower_case = true);
  // From a model file: extra["tokenizer"] ("wordpiece" | "word") and its vocabulary.
  static SentenceCodec from_model(const std::string& tokenizer, const std::vector<std::string>& vocabulary);

  Kind kind() const { return kind_; }
  std::string kind_name() const { return kind_ == Kind::kWord ? "word" : "wordpiece"; }
  std::vector<int> encode(std::string_view sentence) const;
  // Ids -> text (special tokens dropped, WordPiece pieces joined).
  std::string decode(const std::vector<int>& ids) const;
  // Ids -> the token strings themselves ("spray", "##er").
  std::vector<std::string> tokens(const std::vector<int>& ids) const;
  const text::Vocabulary& vocab() const;
  const text::SpecialIds& special() const { return special_; }
  int vocab_size() const { return vocab().size(); }

 private:
  Kind kind_;
  std::shared_ptr<const text::FullTokenizer> wordpiece_;
  std::shared_ptr<const text::WordTokenizer> word_;
  text::SpecialIds special_;
};

}  // namespace aben::train
