// aben-eval: captioning metrics (BLEU-1..4, METEOR, ROUGE-L, CIDEr-D) of predictions
// against references, or of a golden-format file.
//   aben-eval --predictions P --references R [--format text|json|csv] [--per-item FILE]
//   aben-eval --golden cases_public.json --format json --meteor nltk
// (A --scenes FILE option for the simulator's referential success will come with common/sim.)
#include <CLI/CLI.hpp>

#include <fstream>
#include <iostream>

#include "metrics/caption_io.hpp"
#include "metrics/corpus.hpp"
#include "metrics/report.hpp"
#include "util/log.hpp"

namespace {

struct EvalConfig {
  std::string predictions, references, golden, per_item, format = "text", meteor = "1.5";
  std::string wordnet_dir = aben::metrics::kDefaultWordNetDir;
  int threads = 0;
  bool no_meteor = false, quiet = false, progress = false;
};

int run(const EvalConfig& cfg) {
  using namespace aben::metrics;
  const ReportFormat format = parse_report_format(cfg.format);
  std::vector<CaptionItem> items;
  if (!cfg.golden.empty()) {
    items = read_golden(cfg.golden);
  } else {
    const auto preds = read_predictions(cfg.predictions);
    const auto refs = read_references(cfg.references);
    std::vector<std::string> unused;
    items = join_predictions(preds, refs, cfg.references, &unused);
    if (!unused.empty() && !cfg.quiet)
      aben::log::warn("aben-eval: ", unused.size(), " reference id(s) without a prediction are not scored (first: \"",
                      unused.front(), "\"); CIDEr's document frequencies use the scored items only");
  }
  ScoreOptions opt;
  opt.per_item = !cfg.per_item.empty();
  opt.compute_meteor = !cfg.no_meteor;
  opt.meteor = MeteorOptions::by_name(cfg.meteor);
  opt.meteor.wordnet_dir = cfg.wordnet_dir;
  opt.threads = cfg.threads;
  opt.show_progress = !cfg.quiet && (cfg.progress || items.size() >= 2000);
  const CorpusScores scores = score_corpus(items, opt);
  if (opt.compute_meteor && opt.meteor.name == "1.5" && format != ReportFormat::kText && !cfg.quiet)
    aben::log::info("aben-eval: ", kParaphraseNote);
  write_corpus_report(std::cout, scores, format);
  if (!cfg.per_item.empty()) {
    const bool csv = cfg.per_item.size() >= 4 && cfg.per_item.compare(cfg.per_item.size() - 4, 4, ".csv") == 0;
    if (cfg.per_item == "-") {
      write_per_item(std::cout, scores, false);
    } else {
      std::ofstream out(cfg.per_item);
      if (!out) throw std::runtime_error(cfg.per_item + ": cannot open for writing (--per-item)");
      write_per_item(out, scores, csv);
      if (!out) throw std::runtime_error(cfg.per_item + ": write failed (--per-item)");
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  EvalConfig cfg;
  CLI::App app{"aben-eval: BLEU-1..4, METEOR, ROUGE-L and CIDEr-D of generated instructions (coco-caption "
               "compatible; METEOR 1.5 semantics by default, --meteor nltk for NLTK 3.8's meteor_score)"};
  auto* golden = app.add_option("--golden", cfg.golden, "Golden-format file: items with id, candidate, references")
                     ->check(CLI::ExistingFile);
  auto* preds = app.add_option("--predictions,-p", cfg.predictions,
                               "Predictions (JSON, JSON array or JSON Lines): objects with id and candidate/text")
                    ->check(CLI::ExistingFile);
  auto* refs = app.add_option("--references,-r", cfg.references,
                              "References (JSON or JSON Lines): objects with id and a references list")
                   ->check(CLI::ExistingFile);
  preds->needs(refs);
  refs->needs(preds);
  golden->excludes(preds)->excludes(refs);
  app.add_option("--format,-f", cfg.format, "Output: text, json or csv")
      ->check(CLI::IsMember({"text", "json", "csv"}))
      ->capture_default_str();
  app.add_option("--meteor", cfg.meteor, "METEOR setting: 1.5 (METEOR 1.5 semantics) or nltk (NLTK 3.8)")
      ->check(CLI::IsMember({"1.5", "nltk"}))
      ->capture_default_str();
  app.add_flag("--no-meteor", cfg.no_meteor, "Skip METEOR");
  app.add_option("--per-item", cfg.per_item, "Write per-item scores to FILE (.csv: CSV, else JSON Lines; - = stdout)");
  app.add_option("--threads,-j", cfg.threads, "Worker threads (0: one per core)")->capture_default_str();
  app.add_option("--wordnet", cfg.wordnet_dir, "WordNet 3.0 database folder")->capture_default_str();
  app.add_flag("--progress", cfg.progress, "Always show a progress bar (default: from 2000 items)");
  app.add_flag("--quiet,-q", cfg.quiet, "No progress bar, notes or warnings on stderr");
  CLI11_PARSE(app, argc, argv);
  if (cfg.golden.empty() && cfg.predictions.empty()) {
    std::cerr << "aben-eval: error: give --golden FILE, or --predictions FILE and --references FILE\n"
              << "Run with --help for more information.\n";
    return 2;
  }
  try {
    return run(cfg);
  } catch (const std::exception& e) {
    std::cerr << "aben-eval: error: " << e.what() << "\n";
    return 1;
  }
}
