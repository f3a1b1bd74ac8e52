#include "aben/text/vocab.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "aben/text/special_tokens.hpp"
#include "aben/text/unicode.hpp"
#include "aben/util/log.hpp"

namespace aben::text {
std::string python_strip(std::string_view utf8) {
  const std::u32string cp = utf8_decode(utf8);
  std::size_t b = 0, e = cp.size();
  while (b < e && is_python_space(cp[b])) ++b;
  while (e > b && is_python_space(cp[e - 1])) --e;
  return utf8_encode(std::u32string_view(cp).substr(b, e - b));
}

Vocabulary::Vocabulary(std::vector<std::string> tokens) : tokens_(std::move(tokens)) {
  ids_.reserve(tokens_.size());
  for (std::size_t i = 0; i < tokens_.size(); ++i) {
    const int id = static_cast<int>(i);
    auto [it, inserted] = ids_.try_emplace(tokens_[i], id);
    if (!inserted) {
      it->second = id;  // BERT: vocab[token] = index overwrites.
      ++duplicates_;
    }
    std::string_view t = tokens_[i];
    if (t.starts_with(kContinuationPrefix))
      continuation_ids_[std::string(t.substr(kContinuationPrefix.size()))] = id;
  }
}

Vocabulary Vocabulary::parse(std::string_view text, const std::string& source) {
  std::vector<std::string> tokens;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t nl = text.find('\n', pos);
    if (nl == std::string_view::npos) nl = text.size();
    tokens.emplace_back(python_strip(text.substr(pos, nl - pos)));
    pos = nl + 1;
  }
  Vocabulary v(std::move(tokens));
  if (v.duplicates_ > 0)
    log::warn(source, ": vocabulary has ", v.duplicates_,
              " duplicated token(s); the last line of each wins, as in BERT");
  return v;
}

Vocabulary Vocabulary::load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("vocabulary file '" + path + "' cannot be opened");
  std::ostringstream buf;
  buf << in.rdbuf();
  if (in.bad()) throw std::runtime_error("vocabulary file '" + path + "' cannot be read");
  Vocabulary v = parse(buf.str(), path);
  if (v.empty()) throw std::runtime_error("vocabulary file '" + path + "' is empty");
  return v;
}

void Vocabulary::save(const std::string& path) const {
  for (std::size_t i = 0; i < tokens_.size(); ++i) {
    const std::string& t = tokens_[i];
    if (t.empty() || t.find_first_of("\n\r") != std::string::npos || python_strip(t) != t)
      throw std::invalid_argument("Vocabulary::save('" + path + "'): token " + std::to_string(i) + " ('" + t +
                                  "') is empty or has whitespace that a vocab.txt reader strips");
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error("vocabulary file '" + path + "' cannot be created");
  for (const std::string& t : tokens_) out << t << '\n';
  out.flush();
  if (!out) throw std::runtime_error("vocabulary file '" + path + "' could not be written completely");
}

std::optional<int> Vocabulary::find(std::string_view token) const {
  auto it = ids_.find(token);
  if (it == ids_.end()) return std::nullopt;
  return it->second;
}

std::optional<int> Vocabulary::find_continuation(std::string_view suffix) const {
  auto it = continuation_ids_.find(suffix);
  if (it == continuation_ids_.end()) return std::nullopt;
  return it->second;
}

int Vocabulary::id(std::string_view token) const {
  if (auto id = find(token)) return *id;
  throw std::out_of_range("token '" + std::string(token) + "' is not in the vocabulary (" +
                          std::to_string(size()) + " tokens)");
}

const std::string& Vocabulary::token(int id) const {
  if (id < 0 || id >= size())
    throw std::out_of_range("token id " + std::to_string(id) + " is outside the vocabulary [0, " +
                            std::to_string(size()) + ")");
  return tokens_[static_cast<std::size_t>(id)];
}

bool is_special_token(std::string_view token) {
  for (std::string_view s : kSpecialTokens)
    if (token == s) return true;
  return false;
}

SpecialIds special_ids(const Vocabulary& vocab) {
  auto get = [&](std::string_view t) {
    if (auto id = vocab.find(t)) return *id;
    throw std::invalid_argument("the vocabulary (" + std::to_string(vocab.size()) +
                                " tokens) has no special token " + std::string(t));
  };
  SpecialIds ids;
  ids.pad = get(kPadToken);
  ids.unk = get(kUnkToken);
  ids.cls = get(kClsToken);
  ids.sep = get(kSepToken);
  ids.mask = get(kMaskToken);
  return ids;
}

}  // namespace aben::text
