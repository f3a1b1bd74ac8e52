#include "aben/text/tokenizer.hpp"

#include <stdexcept>

#include "aben/text/special_tokens.hpp"
#include "aben/text/unicode.hpp"

namespace aben::text {
namespace {

std::vector<std::u32string> split_on_punctuation(const std::u32string& text) {
  std::vector<std::u32string> out;
  bool start_new_word = true;
  for (char32_t c : text) {
    if (is_bert_punctuation(c)) {
      out.emplace_back(1, c);
      start_new_word = true;
    } else {
      if (start_new_word) out.emplace_back();
      start_new_word = false;
      out.back().push_back(c);
    }
  }
  return out;
}

bool is_ascii_digits(std::string_view s) {
  if (s.empty()) return false;
  for (char c : s)
    if (c < '0' || c > '9') return false;
  return true;
}

}  // namespace

std::vector<std::u32string> whitespace_split(std::u32string_view text) {
  std::vector<std::u32string> out;
  std::size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && is_python_space(text[i])) ++i;
    const std::size_t start = i;
    while (i < text.size() && !is_python_space(text[i])) ++i;
    if (i > start) out.emplace_back(text.substr(start, i - start));
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// BasicTokenizer

std::vector<std::u32string> BasicTokenizer::tokenize_u32(std::u32string_view text) const {
  // _clean_text and _tokenize_chinese_chars in one pass.
  std::u32string cleaned;
  cleaned.reserve(text.size() + 8);
  for (char32_t c : text) {
    if (c == 0 || c == 0xFFFD || is_bert_control(c)) continue;
    if (is_bert_whitespace(c)) {
      cleaned.push_back(U' ');
    } else if (is_cjk_char(c)) {
      cleaned.push_back(U' ');
      cleaned.push_back(c);
      cleaned.push_back(U' ');
    } else {
      cleaned.push_back(c);
    }
  }
  std::vector<std::u32string> out;
  for (std::u32string& token : whitespace_split(cleaned)) {
    if (do_lower_case_) token = strip_accents(to_lower(token));
    for (const std::u32string& piece : split_on_punctuation(token))
      for (std::u32string& word : whitespace_split(piece)) out.push_back(std::move(word));
  }
  return out;
}

std::vector<std::string> BasicTokenizer::tokenize(std::string_view text) const {
  std::vector<std::string> out;
  for (const std::u32string& w : tokenize_u32(utf8_decode(text))) out.push_back(utf8_encode(w));
  return out;
}

// ---------------------------------------------------------------------------------------------
// WordpieceTokenizer

WordpieceTokenizer::WordpieceTokenizer(const Vocabulary& vocab, std::string unk_token,
                                       int max_input_chars_per_word)
    : vocab_(&vocab), unk_token_(std::move(unk_token)), max_chars_(max_input_chars_per_word) {
  if (max_chars_ < 1)
    throw std::invalid_argument("WordpieceTokenizer: max_input_chars_per_word must be >= 1, got " +
                                std::to_string(max_chars_));
  unk_id_ = vocab.find(unk_token_).value_or(-1);
}

void WordpieceTokenizer::tokenize_word(std::string_view word, std::vector<std::string>& out,
                                       std::vector<int>* ids) const {
  // Byte offset of every code point boundary.
  std::vector<std::size_t> bounds;
  bounds.reserve(word.size() + 1);
  for (std::size_t i = 0; i < word.size(); ++i)
    if ((static_cast<unsigned char>(word[i]) & 0xC0) != 0x80) bounds.push_back(i);
  bounds.push_back(word.size());
  const std::size_t n_chars = bounds.size() - 1;

  auto emit_unk = [&] {
    out.push_back(unk_token_);
    if (ids) {
      if (unk_id_ < 0)
        throw std::out_of_range("WordpieceTokenizer: the vocabulary has no unknown token '" + unk_token_ +
                                "'");
      ids->push_back(unk_id_);
    }
  };
  if (n_chars > static_cast<std::size_t>(max_chars_)) {
    emit_unk();
    return;
  }
  const std::size_t out_mark = out.size(), ids_mark = ids ? ids->size() : 0;
  std::size_t start = 0;
  while (start < n_chars) {
    std::size_t end = n_chars;
    std::optional<int> found;
    while (start < end) {
      const std::string_view sub = word.substr(bounds[start], bounds[end] - bounds[start]);
      found = start == 0 ? vocab_->find(sub) : vocab_->find_continuation(sub);
      if (found) break;
      --end;
    }
    if (!found) {
      out.resize(out_mark);
      if (ids) ids->resize(ids_mark);
      emit_unk();
      return;
    }
    out.push_back(vocab_->token(*found));
    if (ids) ids->push_back(*found);
    start = end;
  }
}

std::vector<std::string> WordpieceTokenizer::tokenize(std::string_view text) const {
  std::vector<std::string> out;
  for (const std::u32string& w : whitespace_split(utf8_decode(text)))
    tokenize_word(utf8_encode(w), out, nullptr);
  return out;
}

// ---------------------------------------------------------------------------------------------
// FullTokenizer

FullTokenizer::FullTokenizer(const std::string& vocab_file, bool do_lower_case)
    : FullTokenizer(Vocabulary::load(vocab_file), do_lower_case) {}

FullTokenizer::FullTokenizer(Vocabulary vocab, bool do_lower_case)
    : vocab_(std::move(vocab)), basic_(do_lower_case), wordpiece_(vocab_) {
  if (!vocab_.contains(kUnkToken))
    throw std::invalid_argument("FullTokenizer: the vocabulary (" + std::to_string(vocab_.size()) +
                                " tokens) has no unknown token " + std::string(kUnkToken));
}

FullTokenizer::FullTokenizer(const FullTokenizer& other)
    : vocab_(other.vocab_), basic_(other.basic_), wordpiece_(vocab_) {}

FullTokenizer::FullTokenizer(FullTokenizer&& other) noexcept
    : vocab_(std::move(other.vocab_)), basic_(other.basic_), wordpiece_(vocab_) {}

Encoding FullTokenizer::encode_with_tokens(std::string_view text) const {
  Encoding e;
  for (const std::string& word : basic_.tokenize(text)) wordpiece_.tokenize_word(word, e.tokens, &e.ids);
  return e;
}

std::vector<std::string> FullTokenizer::tokenize(std::string_view text) const {
  std::vector<std::string> out;
  for (const std::string& word : basic_.tokenize(text)) wordpiece_.tokenize_word(word, out, nullptr);
  return out;
}

std::vector<int> FullTokenizer::encode(std::string_view text) const { return encode_with_tokens(text).ids; }

std::vector<int> FullTokenizer::convert_tokens_to_ids(const std::vector<std::string>& tokens) const {
  std::vector<int> ids;
  ids.reserve(tokens.size());
  for (const std::string& t : tokens) ids.push_back(vocab_.id(t));
  return ids;
}

std::vector<std::string> FullTokenizer::convert_ids_to_tokens(const std::vector<int>& ids) const {
  std::vector<std::string> tokens;
  tokens.reserve(ids.size());
  for (int id : ids) tokens.push_back(vocab_.token(id));
  return tokens;
}

std::string FullTokenizer::decode(const std::vector<int>& ids, const DetokenizeOptions& options) const {
  return detokenize(convert_ids_to_tokens(ids), options);
}

// ---------------------------------------------------------------------------------------------
// detokenize

std::string detokenize(const std::vector<std::string>& tokens, const DetokenizeOptions& options) {
  // First join "##" continuations into words.
  std::vector<std::string> words;
  for (const std::string& t : tokens) {
    if (options.skip_special_tokens && t != kUnkToken && is_special_token(t)) continue;
    std::string_view tv = t;
    if (tv.starts_with(kContinuationPrefix) && tv.size() > kContinuationPrefix.size()) {
      tv.remove_prefix(kContinuationPrefix.size());
      if (words.empty())
        words.emplace_back(tv);
      else
        words.back() += tv;
    } else {
      words.emplace_back(tv);
    }
  }
  if (!options.rejoin_punctuation) {
    std::string out;
    for (std::size_t i = 0; i < words.size(); ++i) out += (i ? " " : "") + words[i];
    return out;
  }
  auto in = [](std::string_view w, const auto& set) {
    for (std::string_view s : set)
      if (w == s) return true;
    return false;
  };
  auto is_word = [](std::string_view w) {
    const std::u32string cp = utf8_decode(w);
    return !cp.empty() && !(cp.size() == 1 && is_bert_punctuation(cp[0]));
  };
  static constexpr std::string_view closing[] = {".", ",", "!", "?",      ";",      ":",     "%",
                                                 ")", "]", "}", "\u2026", "\u201d", "\u2019"};
  static constexpr std::string_view opening[] = {"(", "[", "{", "\u00bf", "\u00a1", "$", "#", "@", "\u201c"};
  static constexpr std::string_view infix[] = {"'", "\u2019", "-", "/", "&", "_"};
  static constexpr std::string_view numeric_infix[] = {".", ",", ":"};

  std::string out;
  bool glue_next = true;  // no space before the next word
  for (std::size_t i = 0; i < words.size(); ++i) {
    const std::string& w = words[i];
    const bool has_prev = i > 0, has_next = i + 1 < words.size();
    bool glue_before = glue_next;
    glue_next = false;
    if (has_prev && has_next && in(w, numeric_infix) && is_ascii_digits(words[i - 1]) &&
        is_ascii_digits(words[i + 1])) {
      glue_before = glue_next = true;
    } else if (has_prev && has_next && in(w, infix) && is_word(words[i - 1]) && is_word(words[i + 1])) {
      glue_before = glue_next = true;
    } else if (in(w, closing)) {
      glue_before = true;
    } else if (in(w, opening)) {
      glue_next = true;
    }
    if (!glue_before) out.push_back(' ');
    out += w;
  }
  return out;
}

std::vector<int> used_token_ids(const FullTokenizer& tokenizer, const std::vector<std::string>& texts) {
  std::vector<bool> used(static_cast<std::size_t>(tokenizer.vocab().size()), false);
  for (const auto token : kSpecialTokens)
    if (const auto id = tokenizer.vocab().find(token)) used[static_cast<std::size_t>(*id)] = true;
  for (const auto& text : texts)
    for (const int id : tokenizer.encode(text)) used[static_cast<std::size_t>(id)] = true;
  std::vector<int> ids;
  for (std::size_t id = 0; id < used.size(); ++id)
    if (used[id]) ids.push_back(static_cast<int>(id));
  return ids;
}

}  // namespace aben::text
