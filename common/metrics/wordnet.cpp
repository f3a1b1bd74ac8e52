#include "aben/metrics/wordnet.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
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
  if (!in)
    throw std::runtime_error("WordNet: cannot open " + path + " (is Debian's wordnet-base installed?)");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Fd {
  int fd;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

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
    if (c >= '0' && c <= '9')
      d = c - '0';
    else if (base == 16 && c >= 'a' && c <= 'f')
      d = c - 'a' + 10;
    else if (base == 16 && c >= 'A' && c <= 'F')
      d = c - 'A' + 10;
    else
      throw std::runtime_error(where + ": '" + std::string(s) + "' is not a number");
    v = v * static_cast<std::uint64_t>(base) + static_cast<std::uint64_t>(d);
  }
  return v;
}

struct Substitution {
  std::string_view old_suffix, new_suffix;
};
const std::array<std::vector<Substitution>, 4>& substitutions() {
  static const std::array<std::vector<Substitution>, 4> subs = {
      std::vector<Substitution>{{"s", ""},
                                {"ses", "s"},
                                {"ves", "f"},
                                {"xes", "x"},
                                {"zes", "z"},
                                {"ches", "ch"},
                                {"shes", "sh"},
                                {"men", "man"},
                                {"ies", "y"}},
      std::vector<Substitution>{{"s", ""},
                                {"ies", "y"},
                                {"es", "e"},
                                {"es", ""},
                                {"ed", "e"},
                                {"ed", ""},
                                {"ing", "e"},
                                {"ing", ""}},
      std::vector<Substitution>{{"er", ""}, {"est", ""}, {"er", "e"}, {"est", "e"}},
      std::vector<Substitution>{},
  };
  return subs;
}

}  // namespace

WordNet::MappedFile WordNet::map_file(const std::string& path) {
  Fd f{::open(path.c_str(), O_RDONLY | O_CLOEXEC)};
  if (f.fd < 0)
    throw std::runtime_error("WordNet: cannot open " + path + " (" + std::strerror(errno) +
                             "; is Debian's wordnet-base installed?)");
  struct stat st {};
  if (::fstat(f.fd, &st) != 0 || st.st_size <= 0)
    throw std::runtime_error("WordNet: " + path + " is empty or unreadable");
  void* p = ::mmap(nullptr, static_cast<std::size_t>(st.st_size), PROT_READ, MAP_PRIVATE, f.fd, 0);
  if (p == MAP_FAILED)
    throw std::runtime_error("WordNet: cannot map " + path + " (" + std::strerror(errno) + ")");
  return {static_cast<const char*>(p), static_cast<std::size_t>(st.st_size)};
}

WordNet::WordNet(const std::string& dir) : dir_(dir) {
  for (std::size_t p = 0; p < 4; ++p) {
    const std::string index_path = dir + "/index." + kPosFile[p];
    index_files_[p] = map_file(index_path);
    const std::string_view text = index_files_[p].view();
    auto& lines = index_lines_[p];
    std::size_t start = 0;
    std::string_view prev;
    while (start < text.size()) {
      std::size_t end = text.find('\n', start);
      if (end == std::string_view::npos) end = text.size();
      const std::string_view line = text.substr(start, end - start);
      if (!line.empty() && line[0] != ' ') {  // the licence header lines start with spaces
        const std::string_view lemma = line.substr(0, line.find(' '));
        if (!prev.empty() && !(prev < lemma))
          throw std::runtime_error(index_path + ": entries are not sorted at '" + std::string(lemma) +
                                   "' (a WordNet 3.0 index file is needed)");
        prev = lemma;
        lines.push_back(static_cast<std::uint32_t>(start));
      }
      start = end + 1;
    }
    if (lines.empty()) throw std::runtime_error(index_path + ": no entries");
    const std::string exc_path = dir + "/" + kPosFile[p] + ".exc";
    const std::string exc = read_file(exc_path);
    for_each_line(exc, [&](std::string_view line, std::size_t) {
      const auto tok = split_ws(line);
      if (tok.empty()) return;
      auto& bases = exceptions_[p][std::string(tok[0])];
      bases.clear();
      for (std::size_t k = 1; k < tok.size(); ++k) bases.emplace_back(tok[k]);
    });
    data_files_[p] = map_file(dir + "/data." + kPosFile[p]);
  }
}

WordNet::~WordNet() {
  for (auto* files : {&index_files_, &data_files_})
    for (auto& f : *files)
      if (f.data) ::munmap(const_cast<char*>(f.data), f.size);
}

std::size_t WordNet::lemma_count() const {
  std::size_t n = 0;
  for (const auto& l : index_lines_) n += l.size();
  return n;
}

std::string_view WordNet::find_line(std::string_view lemma, Pos pos) const {
  const auto& lines = index_lines_[pos];
  const std::string_view text = index_files_[pos].view();
  auto lemma_at = [&](std::uint32_t start) {
    const std::string_view rest = text.substr(start);
    return rest.substr(0, rest.find(' '));
  };
  auto it =
      std::lower_bound(lines.begin(), lines.end(), lemma,
                       [&](std::uint32_t start, std::string_view key) { return lemma_at(start) < key; });
  if (it == lines.end() || lemma_at(*it) != lemma) return {};
  const std::string_view rest = text.substr(*it);
  return rest.substr(0, rest.find('\n'));
}

std::vector<std::uint32_t> WordNet::offsets(std::string_view lemma, Pos pos) const {
  const std::string_view line = find_line(lemma, pos);
  if (line.empty()) return {};
  const auto tok = split_ws(line);
  const std::string where = dir_ + "/index." + kPosFile[pos] + " entry '" + std::string(lemma) + "'";
  if (tok.size() < 6) throw std::runtime_error(where + ": malformed index line");
  const auto n_synsets = parse_uint(tok[2], 10, where);
  const auto n_pointers = parse_uint(tok[3], 10, where);
  const std::size_t first = 4 + n_pointers + 2;
  if (tok.size() < first + n_synsets) throw std::runtime_error(where + ": truncated index line");
  std::vector<std::uint32_t> out;
  out.reserve(n_synsets);
  for (std::size_t k = 0; k < n_synsets; ++k)
    out.push_back(static_cast<std::uint32_t>(parse_uint(tok[first + k], 10, where)));
  return out;
}

std::shared_ptr<const WordNet> WordNet::shared(const std::string& dir) {
  static std::mutex mutex;
  static std::map<std::string, std::shared_ptr<const WordNet>> cache;
  std::lock_guard lock(mutex);
  auto& slot = cache[dir];
  if (!slot) slot = std::make_shared<const WordNet>(dir);
  return slot;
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
      for (auto off : offsets(form, static_cast<Pos>(p)))
        out.push_back((static_cast<SynsetId>(p) << 32) | off);
    }
  }
  return out;
}

std::vector<std::string> WordNet::lemma_names(SynsetId id) const {
  const auto p = static_cast<std::size_t>(id >> 32);
  const auto offset = static_cast<std::size_t>(id & 0xffffffffu);
  if (p >= 4 || offset >= data_files_[p].size)
    throw std::out_of_range("WordNet::lemma_names: no synset at offset " + std::to_string(offset) +
                            " of data." + kPosFile[p < 4 ? p : 0]);
  const std::string_view data = data_files_[p].view();
  std::size_t end = data.find('\n', offset);
  if (end == std::string_view::npos) end = data.size();
  const auto tok = split_ws(data.substr(offset, end - offset));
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
