#include "subword_vectors_tool.hpp"

#include <chrono>
#include <cstdio>
#include <ostream>
#include <stdexcept>

#include "aben/model/aben.hpp"
#include "aben/text/embedding_io.hpp"
#include "aben/text/subword_vectors.hpp"
#include "aben/text/wordnet.hpp"
#include "aben/util/log.hpp"

namespace aben::tools {

int default_subword_dim() { return static_cast<int>(model::AbenConfig::preset("cpu").embed); }

void run_subword_vectors(const SubwordVectorsConfig& c, std::ostream& report) {
  if (c.out.empty()) throw std::invalid_argument("no output file (--out)");
  const auto start = std::chrono::steady_clock::now();
  const text::FullTokenizer tokenizer(c.vocab.string());
  const std::vector<text::WordNetSynset> synsets = text::load_wordnet_dictionary(c.wordnet);
  text::WordNetSentenceOptions so;
  so.examples = c.examples;
  so.lemmas_in_definition = c.lemmas;
  const std::vector<std::string> sentences = text::wordnet_sentences(synsets, so);
  if (c.progress)
    log::info("aben-subword-vectors: ", synsets.size(), " synsets, ", sentences.size(), " sentences");

  text::SkipGramOptions o;
  o.dim = c.dim > 0 ? c.dim : default_subword_dim();
  o.epochs = c.epochs;
  o.window = c.window;
  o.negatives = c.negatives;
  o.subsample = c.subsample;
  o.learning_rate = c.learning_rate;
  o.seed = c.seed;
  o.show_progress = c.progress;
  const text::SubwordVectors v = text::train_subword_vectors(tokenizer, sentences, o);

  const std::string ext = c.out.extension().string();
  if (ext == ".npy")
    text::save_npy_matrix(c.out.string(), v.vectors);
  else
    text::save_word2vec_text(c.out.string(), tokenizer.vocab().tokens(), v.vectors);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  report << "synsets=" << synsets.size() << " sentences=" << v.sentences << " tokens=" << v.tokens
         << " covered=" << v.covered << "/" << tokenizer.vocab().size() << " dim=" << o.dim
         << " epochs=" << o.epochs << " seconds=" << static_cast<long>(seconds + 0.5)
         << " out=" << c.out.string() << "\n";

  if (c.neighbours.empty()) return;
  // Neighbours among the tokens that occurred: the others are still random.
  std::vector<bool> unseen(v.occurs.size());
  for (std::size_t i = 0; i < unseen.size(); ++i) unseen[i] = !v.occurs[i];
  for (const std::string& token : c.neighbours) {
    const std::optional<int> id = tokenizer.vocab().find(token);
    if (!id) throw std::invalid_argument("--neighbours: '" + token + "' is not in " + c.vocab.string());
    report << token << ":";
    for (const auto& [j, cos] : text::nearest_neighbours(v.vectors, *id, c.neighbour_count, unseen)) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.2f", cos);
      report << " " << tokenizer.vocab().token(j) << " (" << buf << ")";
    }
    report << "\n";
  }
}

}  // namespace aben::tools
