// aben-eval: captioning metrics (BLEU-1..4, METEOR, ROUGE-L, CIDEr-D) of predictions
// against references, or of a golden-format file.
//   aben-eval --predictions P --references R [--format text|json|csv] [--per-item FILE]
//   aben-eval --golden cases_public.json --format json --meteor nltk
//   aben-eval -p P -r R --scenes scenes.jsonl    # + referential success (common/sim's check)
//   aben-eval -p P -r R --data data/aben-sim     # scenes of a data set, by sample id
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>

#include "aben/metrics/caption_io.hpp"
#include "aben/metrics/corpus.hpp"
#include "aben/metrics/report.hpp"
#include "aben/metrics/scene_targets.hpp"
#include "aben/util/log.hpp"

namespace {

struct EvalConfig {
  std::string predictions, references, golden, per_item, format = "text", meteor = "1.5";
  std::string scenes, data_dir;
  std::string wordnet_dir = aben::metrics::kDefaultWordNetDir;
  int threads = 0;
  bool no_meteor = false, quiet = false, progress = false, timings = false;
};

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

int run(const EvalConfig& cfg) {
  using namespace aben::metrics;
  const auto start = std::chrono::steady_clock::now();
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
      aben::log::warn("aben-eval: ", unused.size(),
                      " reference id(s) without a prediction are not scored (first: \"", unused.front(),
                      "\"); CIDEr's document frequencies use the scored items only");
  }
  // Scenes for the referential check, read before scoring so a bad file fails fast.
  SceneTable scenes;
  const bool referential = !cfg.scenes.empty() || !cfg.data_dir.empty();
  if (referential) {
    const std::string source = cfg.scenes.empty() ? cfg.data_dir + " (--data)" : cfg.scenes;
    scenes = cfg.scenes.empty() ? scene_targets_from_dataset(aben::data::load_dataset(cfg.data_dir))
                                : read_scene_targets(cfg.scenes);
    std::size_t with_scene = 0;
    std::string first_missing;
    for (const auto& item : items) {
      if (scenes.count(item.id))
        ++with_scene;
      else if (first_missing.empty())
        first_missing = item.id;
    }
    if (with_scene == 0)
      throw std::runtime_error(source + ": none of the " + std::to_string(items.size()) +
                               " prediction ids has a scene (first id: \"" + items.front().id + "\")");
    if (with_scene < items.size() && !cfg.quiet)
      aben::log::warn("aben-eval: ", items.size() - with_scene, " of ", items.size(),
                      " item(s) have no scene in ", source, " and are left out of Referential (first: \"",
                      first_missing, "\")");
  }

  const double parse_seconds = seconds_since(start);

  ScoreOptions opt;
  opt.per_item = !cfg.per_item.empty();
  opt.compute_meteor = !cfg.no_meteor;
  opt.meteor = MeteorOptions::by_name(cfg.meteor);
  opt.meteor.wordnet_dir = cfg.wordnet_dir;
  opt.threads = cfg.threads;
  opt.show_progress = !cfg.quiet && (cfg.progress || items.size() >= 2000);
  CorpusScores scores = score_corpus(items, opt);
  if (referential) add_referential_success(scores, items, scenes, cfg.threads);
  if (opt.compute_meteor && opt.meteor.name == "1.5" && format != ReportFormat::kText && !cfg.quiet)
    aben::log::info("aben-eval: ", kParaphraseNote);
  write_corpus_report(std::cout, scores, format);
  if (!cfg.per_item.empty()) {
    const bool csv =
        cfg.per_item.size() >= 4 && cfg.per_item.compare(cfg.per_item.size() - 4, 4, ".csv") == 0;
    if (cfg.per_item == "-") {
      write_per_item(std::cout, scores, false);
    } else {
      std::ofstream out(cfg.per_item);
      if (!out) throw std::runtime_error(cfg.per_item + ": cannot open for writing (--per-item)");
      write_per_item(out, scores, csv);
      if (!out) throw std::runtime_error(cfg.per_item + ": write failed (--per-item)");
    }
  }
  if (cfg.timings) {
    const ScoreTimings& t = scores.timings;
    // One line, seconds; start-up (before main) is the process's wall time minus "main".
    std::fprintf(
        stderr,
        "aben-eval timings (s): parse %.4f tokenize %.4f bleu %.4f rouge %.4f cider %.4f meteor %.4f "
        "main %.4f\n",
        parse_seconds, t.tokenize, t.bleu, t.rouge, t.cider, t.meteor, seconds_since(start));
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  EvalConfig cfg;
  CLI::App app{
      "aben-eval: BLEU-1..4, METEOR, ROUGE-L and CIDEr-D of generated instructions (coco-caption "
      "compatible; METEOR 1.5 semantics by default, --meteor nltk for NLTK 3.8's meteor_score)"};
  auto* golden =
      app.add_option("--golden", cfg.golden, "Golden-format file: items with id, candidate, references")
          ->check(CLI::ExistingFile);
  auto* preds =
      app.add_option("--predictions,-p", cfg.predictions,
                     "Predictions (JSON, JSON array or JSON Lines): objects with id and candidate/text")
          ->check(CLI::ExistingFile);
  auto* refs = app.add_option("--references,-r", cfg.references,
                              "References (JSON or JSON Lines): objects with id and a references list")
                   ->check(CLI::ExistingFile);
  preds->needs(refs);
  refs->needs(preds);
  golden->excludes(preds)->excludes(refs);
  auto* scenes =
      app.add_option("--scenes", cfg.scenes,
                     "Scenes for the referential success: JSON array or JSON Lines of {id, target_id, "
                     "scene} (scene: the simulator's scene-graph object)")
          ->check(CLI::ExistingFile);
  auto* data =
      app.add_option("--data", cfg.data_dir,
                     "Data set folder (annotations.json): referential success with its scene graphs, "
                     "looked up by sample id")
          ->check(CLI::ExistingDirectory);
  scenes->excludes(data);
  app.add_option("--format,-f", cfg.format, "Output: text, json or csv")
      ->check(CLI::IsMember({"text", "json", "csv"}))
      ->capture_default_str();
  app.add_option("--meteor", cfg.meteor, "METEOR setting: 1.5 (METEOR 1.5 semantics) or nltk (NLTK 3.8)")
      ->check(CLI::IsMember({"1.5", "nltk"}))
      ->capture_default_str();
  app.add_flag("--no-meteor", cfg.no_meteor, "Skip METEOR");
  app.add_option("--per-item", cfg.per_item,
                 "Write per-item scores to FILE (.csv: CSV, else JSON Lines; - = stdout)");
  app.add_option("--threads,-j", cfg.threads, "Worker threads (0: one per core)")->capture_default_str();
  app.add_option("--wordnet", cfg.wordnet_dir, "WordNet 3.0 database folder")->capture_default_str();
  app.add_flag("--progress", cfg.progress, "Always show a progress bar (default: from 2000 items)");
  app.add_flag("--timings", cfg.timings,
               "Print the wall seconds of each phase to stderr (parse, tokenize, bleu, rouge, cider, meteor, "
               "main)");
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
