#include "tokenize_tool.hpp"

#include <algorithm>
#include <climits>
#include <istream>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include "aben/text/wordpiece_trainer.hpp"

namespace aben::tools {
namespace {

using nlohmann::json;

std::string dump(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

bool parse_int(const std::string& s, int& value) {
  if (s.empty()) return false;
  std::size_t pos = 0;
  try {
    const long v = std::stol(s, &pos);
    if (pos != s.size() || v < INT32_MIN || v > INT32_MAX) return false;
    value = static_cast<int>(v);
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

// A JSON array of all integers -> ids; of all strings -> tokens.
void from_json_array(const json& a, std::vector<int>& ids, std::vector<std::string>& tokens, bool& have_ids) {
  if (a.empty()) {
    have_ids = true;
    return;
  }
  if (std::all_of(a.begin(), a.end(), [](const json& e) { return e.is_number_integer(); })) {
    for (const json& e : a) ids.push_back(e.get<int>());
    have_ids = true;
  } else if (std::all_of(a.begin(), a.end(), [](const json& e) { return e.is_string(); })) {
    for (const json& e : a) tokens.push_back(e.get<std::string>());
    have_ids = false;
  } else {
    throw std::invalid_argument("the JSON array mixes ids and tokens, or holds something else");
  }
}

}  // namespace

std::string tokenize_line(const text::FullTokenizer& tok, const std::string& line) {
  const text::Encoding e = tok.encode_with_tokens(line);
  return dump(json{{"text", line}, {"tokens", e.tokens}, {"ids", e.ids}});
}

namespace {

// Reads ids or tokens from one --detokenize input line; returns true when they are ids.
bool parse_detokenize_input(const std::string& line, std::vector<int>& ids,
                            std::vector<std::string>& tokens) {
  bool have_ids = true;
  const std::size_t first = line.find_first_not_of(" \t\r");
  if (first != std::string::npos && (line[first] == '[' || line[first] == '{')) {
    // Not JSON (e.g. "[CLS] bring"): read below as whitespace-separated tokens.
    const json j = json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (j.is_array()) {
      from_json_array(j, ids, tokens, have_ids);
      return have_ids;
    }
    if (j.is_object()) {
      const char* key = j.contains("ids") ? "ids" : j.contains("tokens") ? "tokens" : nullptr;
      if (!key) throw std::invalid_argument("the JSON object has neither \"ids\" nor \"tokens\"");
      if (!j[key].is_array()) throw std::invalid_argument(std::string("\"") + key + "\" is not an array");
      from_json_array(j[key], ids, tokens, have_ids);
      return have_ids;
    }
  }
  std::istringstream words(line);
  std::vector<std::string> parts;
  for (std::string w; words >> w;) parts.push_back(w);
  int v = 0;
  if (std::all_of(parts.begin(), parts.end(), [&](const std::string& p) { return parse_int(p, v); })) {
    for (const std::string& p : parts) {
      parse_int(p, v);
      ids.push_back(v);
    }
    return true;
  }
  tokens = std::move(parts);
  return false;
}

}  // namespace

std::string detokenize_line(const text::FullTokenizer& tok, const std::string& line,
                            const text::DetokenizeOptions& options) {
  std::vector<int> ids;
  std::vector<std::string> tokens;
  if (parse_detokenize_input(line, ids, tokens))
    tokens = tok.convert_ids_to_tokens(ids);
  else
    ids = tok.convert_tokens_to_ids(tokens);
  return dump(json{{"text", text::detokenize(tokens, options)}, {"tokens", tokens}, {"ids", ids}});
}

int run_tokenize(const TokenizeConfig& config, std::istream& in, std::ostream& out) {
  const text::FullTokenizer tok(text::Vocabulary::load(config.vocab_path), config.lower_case);
  const text::DetokenizeOptions options{.skip_special_tokens = !config.keep_special_tokens,
                                        .rejoin_punctuation = config.rejoin_punctuation};
  int failures = 0;
  long line_no = 0;
  auto process = [&](const std::string& line) {
    ++line_no;
    try {
      out << (config.detokenize ? detokenize_line(tok, line, options) : tokenize_line(tok, line)) << '\n';
    } catch (const std::exception& e) {
      ++failures;
      out << dump(json{{"line", line_no}, {"error", e.what()}}) << '\n';
    }
  };
  if (config.text) {
    process(*config.text);
  } else {
    for (std::string line; std::getline(in, line);) {
      if (!line.empty() && line.back() == '\r') line.pop_back();
      process(line);
    }
  }
  out.flush();
  return failures;
}

void run_train_vocab(const TokenizeConfig& config, std::istream& in, std::ostream& out) {
  std::vector<std::string> sentences;
  if (config.text) {
    sentences.push_back(*config.text);
  } else {
    for (std::string line; std::getline(in, line);) sentences.push_back(std::move(line));
  }
  text::WordpieceTrainerOptions options;
  options.vocab_size = config.train_vocab_size;
  options.min_word_count = config.min_word_count;
  options.do_lower_case = config.lower_case;
  options.show_progress = true;
  const auto counts = text::count_words(sentences, config.lower_case);
  const text::Vocabulary vocab = text::train_wordpiece_from_counts(counts, options);
  vocab.save(config.vocab_path);
  out << dump(json{{"vocab", config.vocab_path},
                   {"size", vocab.size()},
                   {"sentences", sentences.size()},
                   {"distinct_words", counts.size()}})
      << '\n';
}

}  // namespace aben::tools
