#pragma once
// WordNet 3.0 read natively from the Prolog-free database files of Debian's wordnet-base
// (/usr/share/wordnet: index.{noun,verb,adj,adv}, data.*, *.exc), with NLTK-compatible
// lemmatisation (`morphy`) and synset look-up. Loading takes a fraction of a second; use
// WordNet::shared() to load each folder once per process. All const members are thread-safe.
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
  std::size_t lemma_count() const { return index_.size(); }

 private:
  bool in_index(const std::string& form, Pos pos) const;

  std::string dir_;
  std::unordered_map<std::string, std::array<std::vector<std::uint32_t>, 4>> index_;  // lemma -> pos -> offsets
  std::array<std::unordered_map<std::string, std::vector<std::string>>, 4> exceptions_;
  std::array<std::string, 4> data_;  // whole data.<pos> files
};

}  // namespace aben::metrics
