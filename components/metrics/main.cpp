// aben-metrics: scores the instructions of each run against the references of its queries
// (see metrics.hpp, docs/components.md).
#include <CLI/CLI.hpp>
#include <iostream>

#include "aben/metrics/meteor.hpp"
#include "aben/metrics/wordnet.hpp"
#include "aben/util/cli_checks.hpp"
#include "component/options.hpp"
#include "metrics/metrics_component.hpp"

int main(int argc, char** argv) {
  using namespace aben::metrics_component;
  MetricsConfig cfg;
  std::string meteor = "1.5", wordnet = aben::metrics::kDefaultWordNetDir;
  bool no_meteor = false, no_referential = false, no_table = false;
  CLI::App app{"aben-metrics: joins instructions with the references of their queries and scores every run"};
  aben::component::add_common_options(app, cfg.common);
  app.add_option("--out", cfg.out_dir, "Write <out>/<run_id>/results.jsonl, report.json, report.csv");
  app.add_option("--runs", cfg.runs, "Exit after N complete runs (0: run until stopped)")
      ->check(aben::util::finite_in(0))
      ->capture_default_str();
  app.add_option("--report-period", cfg.report_period_s, "Seconds between running reports")
      ->check(aben::util::finite_in(0.01, 86400))
      ->capture_default_str();
  app.add_option(
         "--final-timeout", cfg.final_timeout_s,
         "After RUN_END, publish the final report when no result came for S seconds (0: wait forever)")
      ->check(aben::util::finite_in(0))
      ->capture_default_str();
  app.add_option("--meteor", meteor, "METEOR setting: 1.5 or nltk (as aben-eval)")
      ->check(CLI::IsMember({"1.5", "nltk"}))
      ->capture_default_str();
  app.add_flag("--no-meteor", no_meteor, "Skip METEOR");
  app.add_option("--wordnet", wordnet, "WordNet 3.0 database folder")->capture_default_str();
  app.add_option("--threads", cfg.options.score.threads, "Scoring threads (0: one per core)")
      ->check(aben::util::finite_in(0, 256))
      ->capture_default_str();
  app.add_flag("--no-referential", no_referential, "Skip the referential check");
  app.add_option("--examples", cfg.examples,
                 "Print N example instructions beside their references at the end")
      ->capture_default_str();
  app.add_flag("--no-table", no_table, "Do not print the metric table when a run completes");
  app.add_option("--announce-grace", cfg.options.announce_grace_s,
                 "Seconds an instruction of a decoder not yet announced by its heartbeat is held before it "
                 "is rejected")
      ->check(aben::util::finite_in(0, 3600))
      ->capture_default_str();
  app.add_option("--max-scene-graph", cfg.options.max_scene_graph_bytes,
                 "Bytes: a larger scene graph is dropped and counted (the run is marked incomplete)")
      ->check(aben::util::finite_in(1))
      ->capture_default_str();
  app.add_option("--max-pending-run", cfg.options.max_pending_bytes_per_run,
                 "Bytes held per run by queries and instructions waiting for their partner")
      ->check(aben::util::finite_in(1))
      ->capture_default_str();
  app.add_option("--max-pending", cfg.options.max_pending_bytes,
                 "Bytes held in all by queries and instructions waiting for their partner")
      ->check(aben::util::finite_in(1))
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  return aben::component::run_main("aben-metrics", [&] {
    aben::component::apply_common_options(cfg.common, "metrics");
    cfg.options.score.compute_meteor = !no_meteor;
    cfg.options.score.meteor = aben::metrics::MeteorOptions::by_name(meteor);
    cfg.options.score.meteor.wordnet_dir = wordnet;
    cfg.options.referential = !no_referential;
    cfg.print_table = !no_table;
    const MetricsSummary s = run_metrics(cfg);
    std::cerr << "aben-metrics: final_reports=" << s.final_reports << " incomplete=" << s.incomplete_reports
              << " scored=" << s.scored << " duplicates=" << s.duplicates << " rejected=" << s.rejected
              << " unannounced=" << s.unannounced << " max_rss_mib=" << s.max_rss_kib / 1024 << std::endl;
    // A report that does not cover its whole run must not pass for a result.
    return s.incomplete_reports > 0 ? kExitIncomplete : 0;
  });
}
