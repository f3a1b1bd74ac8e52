#pragma once
// How reference sentences become target ids and generated ids become sentences again, for
// training and decoding alike. A thin wrapper choosing between
//   "wordpiece": FullTokenizer (a vocabulary learned on the training references, or BERT's
//                vocab.txt) -- the paper's subword tokens;
//   "word":      WordTokenizer (whole words, for the ablation with skip-gram embeddings).
// The kind and the vocabulary travel in the model file (vocabulary + extra["tokenizer"]).
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "aben/text/tokenizer.hpp"
#include "aben/text/vocab.hpp"
#include "aben/text/word_vocab.hpp"

namespace aben::text {

class SentenceCodec {
 public:
  enum class Kind { kWordPiece, kWord };

  SentenceCodec(Kind kind, Vocabulary vocab, bool lower_case = true);
  // From a model file: extra["tokenizer"] ("wordpiece" | "word") and its vocabulary.
  static SentenceCodec from_model(const std::string& tokenizer, const std::vector<std::string>& vocabulary);

  Kind kind() const { return kind_; }
  std::string kind_name() const { return kind_ == Kind::kWord ? "word" : "wordpiece"; }
  std::vector<int> encode(std::string_view sentence) const;
  // Ids -> text (special tokens dropped, WordPiece pieces joined).
  std::string decode(const std::vector<int>& ids) const;
  // Ids -> the token strings themselves ("spray", "##er").
  std::vector<std::string> tokens(const std::vector<int>& ids) const;
  const Vocabulary& vocab() const;
  const SpecialIds& special() const { return special_; }
  int vocab_size() const { return vocab().size(); }

 private:
  Kind kind_;
  std::shared_ptr<const FullTokenizer> wordpiece_;
  std::shared_ptr<const WordTokenizer> word_;
  SpecialIds special_;
};

}  // namespace aben::text
