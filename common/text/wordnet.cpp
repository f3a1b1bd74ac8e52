#include "aben/text/wordnet.hpp"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <stdexcept>
#include <string_view>

namespace aben::text {
namespace {

std::string_view trim(std::string_view s) {
  const auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
  while (!s.empty() && space(s.front())) s.remove_prefix(1);
  while (!s.empty() && space(s.back())) s.remove_suffix(1);
  return s;
}

bool all_digits(std::string_view s, int base) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [&](char c) {
    const auto u = static_cast<unsigned char>(c);
    return base == 16 ? std::isxdigit(u) != 0 : std::isdigit(u) != 0;
  });
}

// The fields of one data line before its '|', read in order; a missing or bad field throws.
class Fields {
 public:
  Fields(std::string_view text, const std::string& where) : where_(where) {
    std::size_t i = 0;
    while (i < text.size()) {
      while (i < text.size() && text[i] == ' ') ++i;
      const std::size_t start = i;
      while (i < text.size() && text[i] != ' ') ++i;
      if (i > start) fields_.push_back(text.substr(start, i - start));
    }
  }
  bool done() const { return next_ == fields_.size(); }
  std::string_view next(const char* what) {
    if (done()) fail(std::string("missing ") + what);
    return fields_[next_++];
  }
  long number(const char* what, int base) {
    const std::string_view f = next(what);
    if (!all_digits(f, base)) fail(std::string(what) + " '" + std::string(f) + "' is not a number");
    return std::stol(std::string(f), nullptr, base);
  }
  [[noreturn]] void fail(const std::string& what) const { throw std::runtime_error(where_ + ": " + what); }

 private:
  std::string where_;
  std::vector<std::string_view> fields_;
  std::size_t next_ = 0;
};

bool is_pos(std::string_view p) {
  return p.size() == 1 && std::string_view("nvasr").find(p[0]) != std::string_view::npos;
}

std::string lemma_text(std::string_view word) {
  for (std::string_view marker : {"(a)", "(p)", "(ip)"})
    if (word.size() > marker.size() && word.substr(word.size() - marker.size()) == marker) {
      word.remove_suffix(marker.size());
      break;
    }
  std::string s(word);
  std::replace(s.begin(), s.end(), '_', ' ');
  return s;
}

void parse_gloss(std::string_view gloss, WordNetSynset& synset) {
  gloss = trim(gloss);
  std::size_t quote = gloss.find('"');
  std::string_view definition = gloss.substr(0, quote);
  definition = trim(definition);
  while (!definition.empty() && (definition.back() == ';' || definition.back() == ' '))
    definition.remove_suffix(1);
  synset.definition = std::string(definition);
  while (quote != std::string_view::npos) {
    const std::size_t close = gloss.find('"', quote + 1);
    const std::string_view example = trim(gloss.substr(
        quote + 1, close == std::string_view::npos ? std::string_view::npos : close - quote - 1));
    if (!example.empty()) synset.examples.emplace_back(example);
    if (close == std::string_view::npos) break;
    quote = gloss.find('"', close + 1);
  }
}

WordNetSynset parse_line(std::string_view line, const std::string& where) {
  const std::size_t bar = line.find('|');
  Fields f(line.substr(0, bar), where);
  if (bar == std::string_view::npos) f.fail("no '|' before the gloss");
  WordNetSynset s;
  s.offset = f.number("synset offset", 10);
  f.number("lex_filenum", 10);
  const std::string_view pos = f.next("ss_type");
  if (!is_pos(pos)) f.fail("ss_type '" + std::string(pos) + "' is not one of n v a s r");
  s.pos = pos[0];
  const long words = f.number("w_cnt", 16);
  if (words < 1) f.fail("w_cnt is 0");
  for (long w = 0; w < words; ++w) {
    s.words.push_back(lemma_text(f.next("word")));
    f.number("lex_id", 16);
  }
  const long pointers = f.number("p_cnt", 10);
  for (long p = 0; p < pointers; ++p) {
    f.next("pointer symbol");
    f.number("pointer offset", 10);
    const std::string_view target = f.next("pointer pos");
    if (!is_pos(target)) f.fail("pointer pos '" + std::string(target) + "' is not one of n v a s r");
    f.number("pointer source/target", 16);
  }
  if (!f.done() && s.pos == 'v') {
    const long frames = f.number("f_cnt", 10);
    for (long k = 0; k < frames; ++k) {
      if (f.next("frame '+'") != "+") f.fail("a verb frame does not start with '+'");
      f.number("f_num", 10);
      f.number("w_num", 16);
    }
  }
  if (!f.done()) f.fail("unexpected field '" + std::string(f.next("")) + "' before the gloss");
  parse_gloss(line.substr(bar + 1), s);
  return s;
}

}  // namespace

std::vector<WordNetSynset> parse_wordnet_data(std::istream& in, const std::string& source) {
  std::vector<WordNetSynset> out;
  std::string line;
  for (long number = 1; std::getline(in, line); ++number) {
    if (line.empty() || line[0] == ' ') continue;  // the licence header
    if (!line.empty() && line.back() == '\r') line.pop_back();
    out.push_back(parse_line(line, source + ":" + std::to_string(number)));
  }
  if (in.bad()) throw std::runtime_error(source + ": read error");
  return out;
}

std::vector<WordNetSynset> load_wordnet_data(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot open the WordNet data file");
  return parse_wordnet_data(in, path.string());
}

std::vector<WordNetSynset> load_wordnet_dictionary(const std::filesystem::path& dir) {
  std::vector<WordNetSynset> out;
  for (const char* name : {"data.noun", "data.verb", "data.adj", "data.adv"}) {
    const std::filesystem::path p = dir / name;
    if (!std::filesystem::is_regular_file(p))
      throw std::runtime_error(dir.string() + ": no WordNet data file " + name +
                               " (expected data.noun, data.verb, data.adj, data.adv; Debian: wordnet-base)");
    std::vector<WordNetSynset> part = load_wordnet_data(p);
    out.insert(out.end(), std::make_move_iterator(part.begin()), std::make_move_iterator(part.end()));
  }
  return out;
}

std::vector<std::string> wordnet_sentences(const std::vector<WordNetSynset>& synsets,
                                           const WordNetSentenceOptions& options) {
  std::vector<std::string> out;
  for (const WordNetSynset& s : synsets) {
    if (!s.definition.empty()) {
      std::string d;
      if (options.lemmas_in_definition) {
        for (std::size_t i = 0; i < s.words.size(); ++i) d += (i ? ", " : "") + s.words[i];
        d += ": ";
      }
      out.push_back(d + s.definition);
    }
    if (options.examples)
      for (const std::string& e : s.examples) out.push_back(e);
  }
  return out;
}

}  // namespace aben::text
