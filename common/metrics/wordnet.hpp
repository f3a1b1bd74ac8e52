#pragma once
// WordNet 3.0 read natively from the Prolog-free database files of Debian's wordnet-base
// (/usr/share/wordnet: index.{noun,verb,adj,adv}, data.*, *.exc), with NLTK-compatible
// lemmatisation (`morphy`) and synset look-up. The index and data files are memory-mapped
// and searched in place (index files are sorted, as WordNet's own binary search needs), so
// loading costs a few milliseconds; WordNet::shared() keeps one instance per folder.
// All const members are thread-safe.
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace aben::metrics {

inline constexpr const char* kDefaultWordNetDir = "/usr/share/wordnet";

class WordNet {
 public:
  enum Pos : std::uint8_t { kNoun = 0, kVerb = 1, kAdj = 2, kAdv = 3 };
  // A synset: (pos << 32) | byte offset in data.<pos>.
  using SynsetId = std::uint64_t;

  // Throws std::runtime_error naming the missing or malformed file.
  explicit WordNet(const std::string& dir);
  static std::shared_ptr<const WordNet> shared(const std::string& dir = kDefaultWordNetDir);

  // NLTK's WordNetCorpusReader._morphy: exception list, then suffix rules applied until
  // forms present in the index for `pos` are found.
  std::vector<std::string> morphy(std::string_view form, Pos pos) const;
  // NLTK's wordnet.synsets(word): for noun, verb, adj, adv, for every morphy form, its synsets.
  std::vector<SynsetId> synsets(std::string_view word) const;
  // The lemma names of a synset as NLTK's Lemma.name() (case kept, adjective markers dropped).
  std::vector<std::string> lemma_names(SynsetId id) const;

  const std::string& dir() const { return dir_; }
  // Number of (lemma, pos) entries of the four index files.
  std::size_t lemma_count() const;
  // Synset offsets of `lemma` for `pos` (empty when absent).
  std::vector<std::uint32_t> offsets(std::string_view lemma, Pos pos) const;

  ~WordNet();
  WordNet(const WordNet&) = delete;
  WordNet& operator=(const WordNet&) = delete;

 private:
  struct MappedFile {
    const char* data = nullptr;
    std::size_t size = 0;
    std::string_view view() const { return {data, size}; }
  };
  static MappedFile map_file(const std::string& path);
  // The index line of `lemma` for `pos`, empty when absent.
  std::string_view find_line(std::string_view lemma, Pos pos) const;
  bool in_index(const std::string& form, Pos pos) const { return !find_line(form, pos).empty(); }

  std::string dir_;
  std::array<MappedFile, 4> index_files_{}, data_files_{};
  std::array<std::vector<std::uint32_t>, 4>
      index_lines_;  // start of every entry line, in file (= lemma) order
  std::array<std::unordered_map<std::string, std::vector<std::string>>, 4> exceptions_;
};

}  // namespace aben::metrics
