#include "aben/train/app.hpp"

#include <fstream>
#include <map>
#include <opencv2/imgproc.hpp>

#include "aben/sim/referential.hpp"
#include "aben/train/history.hpp"
#include "aben/train/loss_plot.hpp"
#include "aben/util/atomic_file.hpp"
#include "aben/util/log.hpp"
#include "aben/util/progress.hpp"

namespace aben::train {

namespace fs = std::filesystem;

TrainSummary run_train_command(const TrainCommand& command) {
  const data::Dataset ds = data::load_dataset(command.data_dir);
  const FeatureTable features = load_feature_table(ds, command.features);
  Trainer trainer(ds, features, command.train);
  const TrainSummary s = trainer.run();
  log::info("training: done, ", s.last_epoch, " epochs; best epoch ", s.best_epoch, " (by ",
            trainer.options().select, "): validation METEOR ", s.best_meteor, ", referential ",
            s.best_referential, " -> ", s.best_checkpoint.string());
  return s;
}

void run_plot_command(const fs::path& csv, const fs::path& png, const std::string& select) {
  const std::vector<EpochRecord> records = read_csv(csv);
  LossPlotOptions plot;
  plot.marked_epoch = best_epoch(records, select);
  plot.marked_label = "best.ckpt (" + select + ")";
  plot.self_critical_from = first_self_critical_epoch(records);
  save_loss_plot(png, records, plot);
  log::info("plot: ", records.size(), " epochs of ", csv.string(), " -> ", png.string());
}

namespace {

void check_backbone(const model::ModelBundle& m, const FeatureTable& f, const fs::path& model_path) {
  if (m.record.backbone_id != f.backbone_id)
    throw std::runtime_error("model " + model_path.string() + " was trained on features of backbone " +
                             m.record.backbone_id + ", but --backbone gives " + f.backbone_id);
}

}  // namespace

// An output of --evaluate goes exactly where its option says, into a folder that exists: checked
// before the decode so a typo costs nothing, and never a folder made on a guess.
void check_output_folder(const fs::path& path, const char* option) {
  if (path.empty()) return;
  const fs::path parent = path.has_parent_path() ? path.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(parent, ec))
    throw std::invalid_argument(std::string(option) + " " + path.string() + ": folder " + parent.string() +
                                " does not exist");
}

EvaluateResult run_evaluate_command(const EvaluateCommand& c) {
  check_output_folder(c.predictions, "--predictions");
  check_output_folder(c.scores, "--scores");
  if (c.rerank != "none" && c.rerank != "check" && c.rerank != "listener")
    throw std::invalid_argument("--rerank must be none, listener or check, got '" + c.rerank + "'");
  if ((c.rerank == "listener") != !c.listener.empty())
    throw std::invalid_argument("--rerank listener and --listener FILE go together");
  const std::unique_ptr<model::Listener> listener =
      c.listener.empty() ? nullptr : model::Listener::load(c.listener);
  model::ModelBundle m = model::load_model_bundle(c.model);
  m.network().set_decode_precision(model::parse_decode_precision(c.precision));
  const data::Dataset ds = data::load_dataset(c.data_dir);
  const FeatureTable features = load_feature_table(ds, c.features);
  check_backbone(m, features, c.model);
  const std::string split_name = c.split ? data::split_name(*c.split) : "all";
  std::vector<std::size_t> samples;
  if (c.split) {
    samples = split_samples(ds, *c.split);
  } else {  // every target of the data set, as a fresh seed's are all unseen
    for (std::size_t i = 0; i < ds.samples().size(); ++i) samples.push_back(i);
  }
  if (samples.empty())
    throw std::invalid_argument("evaluate: the data set has no " + split_name + " samples");
  DecodeRun run;
  run.decode = c.decode;
  run.batch_size = c.batch_size;
  if (c.rerank != "none") {
    run.sampled_candidates = c.sampled_candidates;
    run.sample_temperature = c.sample_temperature;
  }
  run.progress = c.progress;
  run.label = "decode " + split_name;
  std::vector<Prediction> preds;
  if (c.rerank == "none") {
    preds = decode_samples(m, ds, features, samples, run);
  } else if (c.rerank == "check") {
    preds = pick_first_passing(ds, decode_candidates(m, ds, features, samples, run));
  } else {
    preds = pick_by_listener(*listener, ds, features, decode_candidates(m, ds, features, samples, run));
  }
  metrics::ScoreOptions so;
  so.threads = 2;
  so.show_progress = c.progress;
  EvaluateResult r;
  r.report = evaluate_predictions(ds, preds, so);
  r.predictions = c.predictions;
  r.scores = c.scores;
  if (!r.predictions.empty()) write_predictions_jsonl(r.predictions, ds, preds, *m.codec);
  nlohmann::json j = r.report.to_json();
  j["model"] = c.model.string();
  j["split"] = split_name;
  j["beam_width"] = c.decode.beam_width;
  j["decode_precision"] = c.precision;
  j["rerank"] = c.rerank;
  j["sampled_candidates"] = c.rerank == "none" ? 0 : c.sampled_candidates;
  if (listener) j["listener"] = c.listener.string();
  j["unended"] =
      std::count_if(preds.begin(), preds.end(), [](const Prediction& p) { return !p.generation.ended; });
  r.scores_json = j;
  if (!r.scores.empty())
    util::write_file_atomically(r.scores, j.dump(2) + "\n", util::ParentFolder::kMustExist);
  return r;
}

ListenerTrainReport run_listener_train_command(const ListenerTrainCommand& c) {
  if (c.train_data.empty())
    throw std::invalid_argument("aben-listener-train: give at least one --train-data");
  check_output_folder(c.out, "--out");
  const model::ModelBundle m = model::load_model_bundle(c.decoder);
  DecodeRun run;
  run.decode.beam_width = c.beam_width;
  run.sampled_candidates = c.sampled_candidates;
  run.sample_temperature = c.sample_temperature;
  run.progress = c.options.progress;
  const model::ListenerConfig config = model::ListenerConfig::for_model(m.config(), c.config);
  auto examples_of = [&](const fs::path& dir) {
    const data::Dataset ds = data::load_dataset(dir);
    const FeatureTable features = load_feature_table(ds, {c.backbone, {}});
    check_backbone(m, features, c.decoder);  // so the features have the model's sizes too
    run.label = "candidates " + dir.filename().string();
    return listener_examples(config, m, ds, features, run);
  };
  ListenerExamples train;
  for (const auto& dir : c.train_data) train.append(examples_of(dir));
  const ListenerExamples val = examples_of(c.val_data);
  model::Listener listener(config, c.options.seed);
  ListenerTrainReport report = train_listener(listener, train, val, c.options);
  nlohmann::json extra = report.to_json();
  extra["decoder"] = m.id;
  extra["beam_width"] = c.beam_width;
  extra["sampled_candidates"] = c.sampled_candidates;
  extra["sample_temperature"] = c.sample_temperature;
  extra["train_examples"] = train.size();
  extra["train_targets"] = train.targets();
  extra["val_targets"] = val.targets();
  listener.save(c.out, extra);
  util::write_file_atomically(c.out.string() + ".json", extra.dump(2) + "\n", util::ParentFolder::kMustExist);
  return report;
}

void run_train_tool(TrainToolCommand c, std::ostream& out) {
  if (!c.plot_csv.empty()) {
    run_plot_command(c.plot_csv, c.plot_png.empty() ? c.plot_csv.parent_path() / "loss.png" : c.plot_png,
                     c.train.train.select.empty() ? "meteor" : c.train.train.select);
    return;
  }
  if (c.train.data_dir.empty()) throw std::invalid_argument("--data is required (see --help)");
  if (!c.evaluate.model.empty()) {
    c.evaluate.data_dir = c.train.data_dir;
    c.evaluate.features = c.train.features;
    c.evaluate.split = c.split == "all" ? std::nullopt : std::optional(data::parse_split(c.split));
    c.evaluate.progress = c.progress;
    const auto r = run_evaluate_command(c.evaluate);
    out << r.report.to_json().dump(2) << "\n";
    if (!r.predictions.empty()) log::info("predictions: ", r.predictions.string());
    if (!r.scores.empty()) log::info("scores: ", r.scores.string());
    return;
  }
  if (c.train.train.out_dir.empty()) throw std::invalid_argument("--out is required for training");
  c.train.train.schedule = parse_schedule(c.schedule);
  c.train.train.progress = c.progress;
  run_train_command(c.train);
}

AttentionFigureInput figure_input(const data::Dataset& ds, const Prediction& p,
                                  const text::SentenceCodec& codec) {
  const auto& s = ds.samples()[p.sample];
  AttentionFigureInput in;
  cv::Mat bgr = ds.load_image(s);
  in.scene_bgr = bgr;
  in.target = s.target_box;
  in.source = s.source_box;
  in.step_tokens = codec.tokens(p.generation.ids);
  const auto steps = p.generation.linguistic_attention.cols() > 0 ? p.generation.linguistic_attention.cols()
                                                                  : p.generation.visual_attention.cols();
  while (static_cast<Eigen::Index>(in.step_tokens.size()) < steps) in.step_tokens.emplace_back("[SEP]");
  in.generated = p.text;
  in.references = s.references;
  in.visual_attention = p.generation.visual_attention;
  in.map_h = static_cast<int>(p.generation.map_h);
  in.map_w = static_cast<int>(p.generation.map_w);
  in.linguistic_attention = p.generation.linguistic_attention;
  in.title = s.id + " (" + data::split_name(s.split) + ")  target: " + s.target_colour + " " + s.target_kind +
             ", source: " + s.source_finish + " " + s.source_kind;
  if (p.referential)
    in.note = std::string("referential check: ") + (*p.referential ? "pass" : "fail") + " (" +
              p.referential_reason + ")";
  return in;
}

std::vector<fs::path> run_viz_command(const VizCommand& c) {
  if (c.out.empty()) throw std::invalid_argument("aben-viz: no output given (--out)");
  model::ModelBundle m = model::load_model_bundle(c.model);
  const data::Dataset ds = data::load_dataset(c.data_dir);
  const FeatureTable features = load_feature_table(ds, c.features);
  check_backbone(m, features, c.model);

  std::vector<std::size_t> samples;
  if (!c.sample_ids.empty()) {
    std::map<std::string, std::size_t> by_id;
    for (std::size_t i = 0; i < ds.samples().size(); ++i) by_id[ds.samples()[i].id] = i;
    for (const auto& id : c.sample_ids) {
      const auto it = by_id.find(id);
      if (it == by_id.end())
        throw std::invalid_argument("aben-viz: no sample \"" + id + "\" in " + c.data_dir.string());
      samples.push_back(it->second);
    }
  } else {
    samples = split_samples(ds, c.split);
    if (samples.size() > static_cast<std::size_t>(std::max(c.count, 1)))
      samples.resize(static_cast<std::size_t>(std::max(c.count, 1)));
    if (samples.empty())
      throw std::invalid_argument(std::string("aben-viz: the data set has no ") + data::split_name(c.split) +
                                  " samples");
  }
  DecodeRun run;
  run.decode = c.decode;
  auto preds = c.listener.empty() ? decode_samples(m, ds, features, samples, run)
                                  : pick_by_listener(*model::Listener::load(c.listener), ds, features,
                                                     decode_candidates(m, ds, features, samples, run));
  for (auto& p : preds) {
    const auto& s = ds.samples()[p.sample];
    const auto& image = ds.image_of(s);
    if (image.scene && s.target_id >= 0) {
      const auto r = sim::check_reference(*image.scene, s.target_id, p.text);
      p.referential = r.passes;
      p.referential_reason = r.reason;
    }
  }
  const bool single = preds.size() == 1 && c.out.extension() == ".png";
  std::vector<fs::path> written;
  for (const auto& p : preds) {
    const fs::path path = single ? c.out : c.out / (p.id + ".png");
    save_png(path,
             posterize(draw_attention_figure(figure_input(ds, p, *m.codec), c.figure), c.posterize_bits));
    written.push_back(path);
  }
  return written;
}

}  // namespace aben::train
