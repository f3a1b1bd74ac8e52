#include "aben/text/sentence_codec.hpp"

#include <stdexcept>

namespace aben::text {

SentenceCodec::SentenceCodec(Kind kind, Vocabulary vocab, bool lower_case) : kind_(kind) {
  special_ = special_ids(vocab);
  if (kind == Kind::kWord)
    word_ = std::make_shared<const WordTokenizer>(std::move(vocab), lower_case);
  else
    wordpiece_ = std::make_shared<const FullTokenizer>(std::move(vocab), lower_case);
}

SentenceCodec SentenceCodec::from_model(const std::string& tokenizer,
                                        const std::vector<std::string>& vocabulary) {
  if (vocabulary.empty()) throw std::invalid_argument("model file: the vocabulary is empty");
  if (tokenizer == "wordpiece") return SentenceCodec(Kind::kWordPiece, Vocabulary(vocabulary));
  if (tokenizer == "word") return SentenceCodec(Kind::kWord, Vocabulary(vocabulary));
  throw std::invalid_argument("model file: extra[\"tokenizer\"] is \"" + tokenizer +
                              "\", expected \"wordpiece\" or \"word\"");
}

std::vector<int> SentenceCodec::encode(std::string_view sentence) const {
  return word_ ? word_->encode(sentence) : wordpiece_->encode(sentence);
}

std::string SentenceCodec::decode(const std::vector<int>& ids) const {
  return word_ ? word_->decode(ids) : wordpiece_->decode(ids);
}

std::vector<std::string> SentenceCodec::tokens(const std::vector<int>& ids) const {
  std::vector<std::string> out;
  out.reserve(ids.size());
  for (int id : ids) out.push_back(vocab().token(id));
  return out;
}

const Vocabulary& SentenceCodec::vocab() const { return word_ ? word_->vocab() : wordpiece_->vocab(); }

}  // namespace aben::text
