#pragma once
// WordNet 3.0 data files (wndb(5): data.noun, data.verb, data.adj, data.adv, as Debian's
// wordnet-base installs them in /usr/share/wordnet) read as English sentences: each synset's
// gloss split into its definition and its quoted examples. The text that pretrains aben's
// subword embeddings (subword_vectors.hpp), the stand-in for BERT's.
//
// A data line is
//   offset lex_filenum ss_type w_cnt (word lex_id){w_cnt} p_cnt (symbol offset pos st){p_cnt}
//   [f_cnt (+ f_num w_num){f_cnt}]  | gloss
// with w_cnt two hex digits, p_cnt three decimal digits, verb frames only in data.verb. Lines
// that start with a space are the licence header and are skipped. The gloss is
//   definition[; definition...][; "example"[; "example"...]]  (sometimes text after an example)
// Words are written with '_' for spaces and may carry an adjective marker "(a)", "(p)", "(ip)".
#include <filesystem>
#include <istream>
#include <string>
#include <vector>

namespace aben::text {

struct WordNetSynset {
  long offset = 0;                    // the synset's byte offset in its file (its id there)
  char pos = 'n';                     // ss_type: n v a s r
  std::vector<std::string> words;     // lemmas, '_' turned into ' ', adjective markers removed
  std::string definition;             // the gloss before its first quoted example, trimmed
  std::vector<std::string> examples;  // the quoted examples, without their quotes
};

// Parses one data file's text. `source` names it in messages. Throws std::runtime_error
// "<source>:<line>: <what>" on a malformed data line (a bad or missing field, fewer fields than
// its counts say, no '|' before the gloss).
std::vector<WordNetSynset> parse_wordnet_data(std::istream& in, const std::string& source);
// Reads one file. Throws std::runtime_error naming it if it cannot be opened.
std::vector<WordNetSynset> load_wordnet_data(const std::filesystem::path& path);
// Reads data.noun, data.verb, data.adj and data.adv of a WordNet dictionary folder, in that
// order. Throws naming the folder and the file if one is missing.
std::vector<WordNetSynset> load_wordnet_dictionary(const std::filesystem::path& dir);

struct WordNetSentenceOptions {
  // Prefix each definition with the synset's lemmas ("cup: a small open container ..."), so a
  // word is trained beside the words that define it.
  bool lemmas_in_definition = true;
  bool examples = true;  // one sentence per quoted example
};

// The sentences of `synsets`, in order: per synset its definition (if not empty), then its examples.
std::vector<std::string> wordnet_sentences(const std::vector<WordNetSynset>& synsets,
                                           const WordNetSentenceOptions& options = {});

}  // namespace aben::text
