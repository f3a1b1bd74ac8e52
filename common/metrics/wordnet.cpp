#include "metrics/wordnet.hpp"

#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>

namespace aben::metrics {
namespace {

constexpr std::array<const char*, 4> kPosFile = {"noun", "verb", "adj", "adv"};

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("WordNet: cannot open " + path + " (is Debian's wordnet-base installed?)");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string_view> split_ws(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    std::size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

template <typename F>
void for_each_line(const std::string& text, F&& f) {
  std::size_t start = 0, line_no = 1;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    f(std::string_view(text).substr(start, end - start), line_no++);
    start = end + 1;
  }
}

std::uint64_t parse_uint(std::string_view s, int base, const std::string& where) {
  if (s.empty()) throw std::runtime_error(where + ": expected a number");
  std::uint64_t v = 0;
  for (char c : s) {
    int d;
    if (c >= '0' && c <= '9') d = c - '0';
    else if (base == 16 && c >= 'a' && c <= 'f') d = c - 'a' + 10;
    else if (base == 16 && c >= 'A' && c <= 'F') d = c - 'A' + 10;
    else throw std::runtime_error(where + ": '" + std::string(s) + "' is not a number");
    v = v * static_cast<std::uint64_t>(base) + static_cast<std::uint64_t>(d);
  }
  return v;
}

struct Substitution {
  std::string_view old_suffix, new_suffix;
};
const std::array<std::vector<Substitution>, 4>& substitutions() {
  static const std::array<std::vector<Substitution>, 4> subs = {
      std::vector<Substitution>{{"s", ""}, {"ses", "s"}, {"ves", "f"}, {"xes", "x"}, {"zes", "z"},
                                {"ches", "ch"}, {"shes", "sh"}, {"men", "man"}, {"ies", "y"}},
      std::vector<Substitution>{{"s", ""}, {"ies", "y"}, {"es", "e"}, {"es", ""}, {"ed", "e"}, {"ed", ""},
                                {"ing", "e"}, {"ing", ""}},
      std::vector<Substitution>{{"er", ""}, {"est", ""}, {"er", "e"}, {"est", "e"}},
      std::vector<Substitution>{},
  };
  return subs;
}

}  // namespace

WordNet::WordNet(const std::string& dir) : dir_(dir) {
  for (std::size_t p = 0; p < 4; ++p) {
    const std::string index_path = dir + "/index." + kPosFile[p];
    const std::string text = read_file(index_path);
    for_each_line(text, [&](std::string_view line, std::size_t line_no) {
      if (line.empty() || line[0] == ' ') return;  // licence header
      const auto tok = split_ws(line);
      const std::string where = index_path + ":" + std::to_string(line_no);
      if (tok.size() < 6) throw std::runtime_error(where + ": malformed index line");
      const auto n_synsets = parse_uint(tok[2], 10, where);
      const auto n_pointers = parse_uint(tok[3], 10, where);
      const std::size_t first_offset = 4 + n_pointers + 2;
      if (tok.size() < first_offset + n_synsets) throw std::runtime_error(where + ": truncated index line");
      auto& offsets = index_[std::string(tok[0])][p];
      offsets.clear();
      for (std::size_t k = 0; k < n_synsets; ++k)
        offsets.push_back(static_cast<std::uint32_t>(parse_uint(tok[first_offset + k], 10, where)));
    });
    const std::string exc_path = dir + "/" + kPosFile[p] + ".exc";
    const std::string exc = read_file(exc_path);
    for_each_line(exc, [&](std::string_view line, std::size_t) {
      const auto tok = split_ws(line);
      if (tok.empty()) return;
      auto& bases = exceptions_[p][std::string(tok[0])];
      bases.clear();
      for (std::size_t k = 1; k < tok.size(); ++k) bases.emplace_back(tok[k]);
    });
    data_[p] = read_file(dir + "/data." + kPosFile[p]);
  }
  if (index_.empty()) throw std::runtime_error("WordNet: no lemma found in " + dir + "/index.*");
}

std::shared_ptr<const WordNet> WordNet::shared(const std::string& dir) {
  static std::mutex mutex;
  static std::map<std::string, std::shared_ptr<const WordNet>> cache;
  std::lock_guard lock(mutex);
  auto& slot = cache[dir];
  if (!slot) slot = std::make_shared<const WordNet>(dir);
  return slot;
}

bool WordNet::in_index(const std::string& form, Pos pos) const {
  auto it = index_.find(form);
  return it != index_.end() && !it->second[pos].empty();
}

std::vector<std::string> WordNet::morphy(std::string_view form_in, Pos pos) const {
  const std::string form(form_in);
  const auto& subs = substitutions()[pos];
  auto apply_rules = [&](const std::vector<std::string>& forms) {
    std::vector<std::string> out;
    for (const auto& f : forms)
      for (const auto& s : subs)
        if (f.size() >= s.old_suffix.size() &&
            std::string_view(f).substr(f.size() - s.old_suffix.size()) == s.old_suffix)
          out.push_back(f.substr(0, f.size() - s.old_suffix.size()) + std::string(s.new_suffix));
    return out;
  };
  auto filter_forms = [&](const std::vector<std::string>& forms) {
    std::vector<std::string> out;
    for (const auto& f : forms) {
      if (!in_index(f, pos)) continue;
      bool seen = false;
      for (const auto& o : out) seen = seen || o == f;
      if (!seen) out.push_back(f);
    }
    return out;
  };
  if (auto it = exceptions_[pos].find(form); it != exceptions_[pos].end()) {
    std::vector<std::string> forms{form};
    forms.insert(forms.end(), it->second.begin(), it->second.end());
    return filter_forms(forms);
  }
  std::vector<std::string> forms = apply_rules({form});
  std::vector<std::string> first{form};
  first.insert(first.end(), forms.begin(), forms.end());
  auto results = filter_forms(first);
  if (!results.empty()) return results;
  while (!forms.empty()) {
    forms = apply_rules(forms);
    results = filter_forms(forms);
    if (!results.empty()) return results;
  }
  return {};
}

std::vector<WordNet::SynsetId> WordNet::synsets(std::string_view word) const {
  std::string lemma(word);
  for (auto& c : lemma)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  std::vector<SynsetId> out;
  for (std::uint8_t p = 0; p < 4; ++p) {
    for (const auto& form : morphy(lemma, static_cast<Pos>(p))) {
      auto it = index_.find(form);
      if (it == index_.end()) continue;
      for (auto off : it->second[p]) out.push_back((static_cast<SynsetId>(p) << 32) | off);
    }
  }
  return out;
}

std::vector<std::string> WordNet::lemma_names(SynsetId id) const {
  const auto p = static_cast<std::size_t>(id >> 32);
  const auto offset = static_cast<std::size_t>(id & 0xffffffffu);
  if (p >= 4 || offset >= data_[p].size())
    throw std::out_of_range("WordNet::lemma_names: no synset at offset " + std::to_string(offset) + " of data." +
                            kPosFile[p < 4 ? p : 0]);
  const std::string& data = data_[p];
  std::size_t end = data.find('\n', offset);
  if (end == std::string::npos) end = data.size();
  const auto tok = split_ws(std::string_view(data).substr(offset, end - offset));
  const std::string where = dir_ + "/data." + kPosFile[p] + " offset " + std::to_string(offset);
  if (tok.size() < 4) throw std::runtime_error(where + ": malformed synset line");
  const auto n_words = parse_uint(tok[3], 16, where);
  std::vector<std::string> names;
  for (std::size_t k = 0; k < n_words; ++k) {
    const std::size_t at = 4 + 2 * k;
    if (at >= tok.size()) throw std::runtime_error(where + ": truncated synset line");
    std::string name(tok[at]);
    // Adjective syntactic markers: "(a)", "(p)", "(ip)".
    if (!name.empty() && name.back() == ')') {
      const auto open = name.find('(');
      if (open != std::string::npos) name.resize(open);
    }
    names.push_back(std::move(name));
  }
  return names;
}

}  // namespace aben::metrics
