// aben-paper-table: the paper's table from the runs of launch_scripts/paper_table.sh
// (common/stats/paper_table.hpp does the work).
//   aben-paper-table table --results results/paper_table --data data/sim
//     --json docs/paper_table.json --markdown docs/paper_table.md  (also prints the markdown)
//   aben-paper-table compact --in full.jsonl --predictions predictions.jsonl [--references refs.jsonl]
//   aben-paper-table most-frequent --data data/sim --references refs.jsonl --predictions predictions.jsonl
//     (the trivial baseline: the training split's most frequent reference for every test sample)
#include <CLI/CLI.hpp>
#include <iostream>

#include "aben/data/dataset.hpp"
#include "aben/stats/paper_table.hpp"
#include "aben/util/atomic_file.hpp"
#include "aben/util/log.hpp"

int main(int argc, char** argv) {
  namespace st = aben::stats;
  CLI::App app{
      "The paper's table (5 rows x seeds, mean, std, Welch's t-test against ABEN (TF)) from finished runs"};
  app.require_subcommand(1);

  st::PaperTableOptions table;
  std::string json_out, markdown_out;
  auto* t = app.add_subcommand("table", "read <results>/<row>/seed<k>/scores.json, print the markdown table");
  t->add_option("--results", table.results, "folder of the row folders (vse, multi-abn, ...)")
      ->required()
      ->check(CLI::ExistingDirectory);
  t->add_option("--data", table.data, "the data set, as the JSON names it")->required();
  t->add_option("--predictions-prefix", table.predictions_prefix, "prefix of each run's predictions path")
      ->capture_default_str();
  t->add_option("--trivial", table.trivial,
                "folder of the trivial baseline (most-frequent's predictions.jsonl, aben-eval's scores.json)")
      ->check(CLI::ExistingDirectory);
  t->add_option("--json", json_out, "write the table JSON here");
  t->add_option("--markdown", markdown_out, "write the markdown table here");

  std::string full, predictions, references;
  auto* c =
      app.add_subcommand("compact", "aben-train's predictions JSONL -> {id, candidate} lines (+ references)");
  c->add_option("--in", full, "aben-train --evaluate --predictions output")
      ->required()
      ->check(CLI::ExistingFile);
  c->add_option("--predictions", predictions, "write {\"id\", \"candidate\"} lines here")->required();
  c->add_option("--references", references, "also write {\"id\", \"references\"} lines here (aben-eval -r)");

  std::string data_dir, test_references, constant_predictions;
  auto* m = app.add_subcommand("most-frequent",
                               "the trivial baseline: the training split's most frequent reference, said for "
                               "every sample of a --references file");
  m->add_option("--data", data_dir, "the data set (its training references)")
      ->required()
      ->check(CLI::ExistingDirectory);
  m->add_option("--references", test_references, "the test references ({\"id\", \"references\"} lines)")
      ->required()
      ->check(CLI::ExistingFile);
  m->add_option("--predictions", constant_predictions, "write {\"id\", \"candidate\"} lines here")
      ->required();
  CLI11_PARSE(app, argc, argv);

  try {
    aben::log::set_tag("aben-paper-table");
    if (*t) {
      const auto j = st::build_paper_table(table);
      const std::string md = st::paper_table_markdown(j);
      if (!json_out.empty()) aben::util::write_file_atomically(json_out, j.dump(2) + "\n");
      if (!markdown_out.empty()) aben::util::write_file_atomically(markdown_out, md);
      std::cout << md;
    } else if (*c) {
      const std::size_t n = st::write_compact_predictions(full, predictions, references);
      aben::log::info(n, " predictions: ", predictions);
    } else {
      const auto ds = aben::data::load_dataset(data_dir);
      std::vector<std::string> sentences;
      for (const auto* sample : ds.samples(aben::data::Split::kTrain))
        sentences.insert(sentences.end(), sample->references.begin(), sample->references.end());
      const std::string sentence = st::most_frequent_sentence(sentences);
      const std::size_t n = st::write_constant_predictions(test_references, sentence, constant_predictions);
      aben::log::info("\"", sentence, "\" (the most frequent of ", sentences.size(),
                      " training references) for ", n, " samples: ", constant_predictions);
    }
    return 0;
  } catch (const std::exception& e) {
    aben::log::error(e.what());
    return 2;
  }
}
