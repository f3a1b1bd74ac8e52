#pragma once
// What the command lines aben-train and aben-viz do, as library functions (main.cpp only parses
// options into these structs).
//
//   train:     data set + backbone -> feature cache -> Trainer::run() (trainer.hpp)
//   evaluate:  model file + data set -> decode a split -> predictions JSONL + scores JSON
//   visualise: model file + data set + sample -> attention picture PNG (attention_figure.hpp)
#include <filesystem>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "aben/data/dataset.hpp"
#include "aben/model/aben.hpp"
#include "aben/model/model_bundle.hpp"
#include "aben/train/attention_figure.hpp"
#include "aben/train/batching.hpp"
#include "aben/train/evaluate.hpp"
#include "aben/train/listener_training.hpp"
#include "aben/train/trainer.hpp"
#include "aben/vision/open_backbone.hpp"

namespace aben::train {

// Where the backbone features come from: a backbone (a native checkpoint or an OpenCV DNN model
// cut at a layer) and the feature cache file.
struct FeatureSourceOptions {
  vision::BackboneSpec backbone;
  std::filesystem::path cache;  // feature cache file (built when missing or stale); empty:
                                // <data dir>/features_<backbone id>.bin
};

// Loads the backbone and the feature cache (building / rebuilding it when needed) and returns
// the table of every sample's features. Throws naming the file on errors.
FeatureTable load_feature_table(const data::Dataset& ds, const FeatureSourceOptions& options);

struct TrainCommand {
  std::filesystem::path data_dir;
  FeatureSourceOptions features;
  TrainOptions train;
};
TrainSummary run_train_command(const TrainCommand& command);

// Redraws a run's loss plot (Fig. 4) from its train_log.csv into `png`: the epoch `select`
// keeps is marked, and where self-critical training starts (the first epoch with a reward).
// Throws std::runtime_error naming the file when the CSV cannot be read or the PNG written.
void run_plot_command(const std::filesystem::path& csv, const std::filesystem::path& png,
                      const std::string& select);

struct EvaluateCommand {
  std::filesystem::path model;  // a model file (best.ckpt, models/aben-cpu.ckpt)
  std::filesystem::path data_dir;
  FeatureSourceOptions features;
  std::optional<data::Split> split = data::Split::kTest;  // nullopt: every sample (--split all)
  model::DecodeOptions decode{model::kDefaultToolBeamWidth};
  int batch_size = 64;
  std::string precision = "fp32";  // the weights decoding streams: fp32 | bf16 (model::DecodePrecision)
  // Which of the beam's finished candidates is kept: "none" (the most likely), "listener" (the
  // one `listener` finds least ambiguous), "check" (the first that passes the referential check:
  // the oracle, a ceiling for any reranker; it needs the scene graphs).
  std::string rerank = "none";
  std::filesystem::path listener;  // a listener file (aben-listener-train) for rerank "listener"
  int sampled_candidates = 0;      // more candidates drawn from P_g for the reranker (DecodeRun)
  double sample_temperature = 1.0;
  // Written only when given, into a folder that must exist (--predictions, --scores).
  std::filesystem::path predictions;  // JSONL, one line per sample
  std::filesystem::path scores;       // JSON: the report with model, split, beam_width, unended
  bool progress = true;
};
struct EvaluateResult {
  EvaluationReport report;
  std::filesystem::path predictions, scores;  // where they were written; empty when not asked for
  nlohmann::json scores_json;                 // what --scores holds
};
EvaluateResult run_evaluate_command(const EvaluateCommand& command);

// aben-listener-train: decode the candidates of a decoder on data sets it was not trained on,
// label them with the referential check, train a listener, keep its best validation epoch.
struct ListenerTrainCommand {
  std::filesystem::path decoder;                  // model file whose beam the listener reranks
  std::vector<std::filesystem::path> train_data;  // simulated data sets (other seeds than the decoder's)
  std::filesystem::path val_data;
  vision::BackboneSpec backbone;
  std::filesystem::path out;  // the listener file; report.json beside it
  int beam_width = 8;
  int sampled_candidates = 0;  // drawn candidates beside the beam's (DecodeRun)
  double sample_temperature = 1.0;
  model::ListenerConfig config;  // hash_dim, hidden sizes; the feature sizes come from the data
  ListenerTrainOptions options;
};
ListenerTrainReport run_listener_train_command(const ListenerTrainCommand& command);

// aben-train's modes, chosen by the options it was given: with plot_csv, redraw a loss plot
// (run_plot_command); with evaluate.model, score a model (run_evaluate_command, the data set and
// backbone of `train`); else train (run_train_command).
struct TrainToolCommand {
  TrainCommand train;
  EvaluateCommand evaluate;                  // model, decode and output paths; the rest comes from `train`
  std::string schedule = "tf";               // train: "tf" | "ss" (parse_schedule)
  std::string split = "test";                // evaluate: "train" | "val" | "test" | "all"
  std::filesystem::path plot_csv, plot_png;  // plot: train_log.csv; the PNG (default: loss.png beside it)
  bool progress = true;
};
// Runs the chosen mode; the evaluation report goes to `out` as JSON. Throws std::invalid_argument
// when an option the mode needs is missing, else what the command throws.
void run_train_tool(TrainToolCommand command, std::ostream& out);

struct VizCommand {
  std::filesystem::path model, data_dir, out;
  FeatureSourceOptions features;
  std::vector<std::string> sample_ids;  // empty: the first `count` samples of `split`
  data::Split split = data::Split::kTest;
  int count = 1;
  model::DecodeOptions decode{model::kDefaultToolBeamWidth};
  std::filesystem::path listener;  // when given, the beam candidate this listener keeps (--rerank listener)
  AttentionFigureOptions figure;
  int posterize_bits = 8;  // < 8: posterize() before writing (small PNGs for docs)
};
// Writes one PNG per sample (out is a file for one sample, else a folder of <id>.png). Returns
// the paths written.
std::vector<std::filesystem::path> run_viz_command(const VizCommand& command);

// The figure input of one decoded sample (scene, boxes, tokens, attention).
AttentionFigureInput figure_input(const data::Dataset& ds, const Prediction& p,
                                  const text::SentenceCodec& codec);

}  // namespace aben::train
