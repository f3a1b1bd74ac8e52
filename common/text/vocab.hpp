#pragma once
// A WordPiece vocabulary: one token per line of a vocab.txt, id = line number - 1, exactly as
// google-research/bert's load_vocab reads it (each line stripped of Unicode whitespace, a last
// line without '\n' accepted; a duplicated token maps to its last line, as in BERT's dict).
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace aben::text {

struct StringHash {
  using is_transparent = void;
  std::size_t operator()(std::string_view s) const noexcept { return std::hash<std::string_view>{}(s); }
};
using TokenIdMap = std::unordered_map<std::string, int, StringHash, std::equal_to<>>;

class Vocabulary {
 public:
  Vocabulary() = default;
  // id = index in `tokens`.
  explicit Vocabulary(std::vector<std::string> tokens);

  // Reads a vocab.txt. Throws std::runtime_error naming the path if it cannot be read or is empty.
  static Vocabulary load(const std::string& path);
  // Parses the text of a vocab.txt (`source` names it in messages).
  static Vocabulary parse(std::string_view text, const std::string& source = "<memory>");
  // Writes one token per line with a final '\n'. Throws if a token cannot survive a reload
  // (empty, contains a line break, or has leading/trailing whitespace) or the file cannot be written.
  void save(const std::string& path) const;

  int size() const { return static_cast<int>(tokens_.size()); }
  bool empty() const { return tokens_.empty(); }
  std::optional<int> find(std::string_view token) const;
  // The id of "##" + suffix, without building the string.
  std::optional<int> find_continuation(std::string_view suffix) const;
  bool contains(std::string_view token) const { return find(token).has_value(); }
  // Throws std::out_of_range naming the token when it is not in the vocabulary.
  int id(std::string_view token) const;
  // Throws std::out_of_range naming the id when it is outside [0, size).
  const std::string& token(int id) const;
  const std::vector<std::string>& tokens() const { return tokens_; }
  // Number of lines whose token also appears on a later line (BERT keeps the later id).
  int duplicate_count() const { return duplicates_; }

 private:
  std::vector<std::string> tokens_;  // (size) id -> token
  TokenIdMap ids_;                   // token -> id
  TokenIdMap continuation_ids_;      // "x" -> id of "##x"
  int duplicates_ = 0;
};

// The ids of the special tokens in `vocab` (see special_tokens.hpp). Throws std::invalid_argument
// naming the first missing special token.
struct SpecialIds {
  int pad = 0, unk = 0, cls = 0, sep = 0, mask = 0;
  int bos() const { return cls; }
  int eos() const { return sep; }
};
SpecialIds special_ids(const Vocabulary& vocab);
bool is_special_token(std::string_view token);

// Python's str.strip() on a UTF-8 string (Unicode whitespace, see is_python_space); invalid
// UTF-8 bytes are dropped.
std::string python_strip(std::string_view utf8);

}  // namespace aben::text
