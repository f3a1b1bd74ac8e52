// A downstream use of aben's libraries: learn a WordPiece vocabulary from a few references,
// tokenize an instruction with it (aben::text), score instructions against their references
// (aben::metrics, pycocoevalcap's names), and print both as JSON. Runs with no arguments.
#include <aben/metrics/corpus.hpp>
#include <aben/text/tokenizer.hpp>
#include <aben/text/wordpiece_trainer.hpp>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

int main() {
  // Two generated instructions with their references (CIDEr needs more than one item: its
  // document frequencies come from the corpus).
  const std::vector<aben::metrics::CaptionItem> items = {
      {"glass",
       "bring me the blue glass next to the teddy bear on the metal wagon",
       {"bring me the blue glass beside the teddy bear on the metal wagon",
        "take the blue cup next to the bear on the wagon", "fetch the blue glass on the metal wagon"}},
      {"bottle",
       "take the green bottle from the top shelf",
       {"take the green bottle on the top shelf", "fetch the bottle from the shelf"}},
  };
  try {
    std::vector<std::string> sentences;
    for (const auto& item : items)
      sentences.insert(sentences.end(), item.references.begin(), item.references.end());
    aben::text::WordpieceTrainerOptions vocab_options;
    vocab_options.vocab_size = 200;
    const aben::text::FullTokenizer tokenizer(aben::text::train_wordpiece(sentences, vocab_options));
    const aben::text::Encoding encoding = tokenizer.encode_with_tokens(items.front().candidate);

    aben::metrics::ScoreOptions score_options;
    score_options.threads = 1;
    const aben::metrics::CorpusScores scores = aben::metrics::score_corpus(items, score_options);

    nlohmann::json out;
    out["sentence"] = items.front().candidate;
    out["tokens"] = encoding.tokens;
    out["ids"] = encoding.ids;
    out["items"] = scores.n_items;
    for (const std::string_view name : aben::metrics::kMetricNames)
      out["scores"][std::string(name)] = scores.get(name);
    std::cout << out.dump(2) << '\n';
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "aben_consumer: error: " << e.what() << '\n';
    return 1;
  }
}
