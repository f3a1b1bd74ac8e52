// aben-backbone-train: pre-trains the native backbone on the object and furniture crops of a
// data set (kind + colour heads), reports held-out accuracy and writes the checkpoint.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "aben/data/dataset.hpp"
#include "aben/features/dataset_crops.hpp"
#include "aben/features/feature_cache.hpp"
#include "aben/nn/gemm.hpp"
#include "aben/util/hash.hpp"
#include "aben/util/log.hpp"
#include "aben/vision/backbone_trainer.hpp"
#include "aben/vision/native_backbone.hpp"

namespace {

using namespace aben;
using namespace aben::vision;
using namespace aben::features;

// Accuracy on the object crops and on the furniture crops of `set` separately.
nlohmann::json split_accuracy(CropClassifier& model, const CropSet& set, int object_kinds) {
  CropSet objects{set.images, {}}, furniture{set.images, {}};
  for (const auto& e : set.examples) (e.kind < object_kinds ? objects : furniture).examples.push_back(e);
  nlohmann::json j;
  const Accuracy o = model.evaluate(objects);
  j["objects"] = {{"count", objects.examples.size()}, {"kind", o.kind}, {"colour", o.colour}};
  if (!furniture.examples.empty()) {
    const Accuracy f = model.evaluate(furniture);
    j["furniture"] = {{"count", furniture.examples.size()}, {"kind", f.kind}, {"finish", f.colour}};
  }
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"aben-backbone-train: pre-train the native backbone on data-set crops (kind + colour)"};
  std::string data_dir, out = "models/backbone.ckpt", level = "info", channels = "64,128,128,128";
  TrainConfig cfg;
  NativeCnnConfig cnn;
  bool no_furniture = false;
  int threads = 2;
  app.add_option("--data", data_dir, "data set folder (annotations.json + images/); required to train");
  app.add_option("--out", out, "checkpoint to write")->capture_default_str();
  app.add_option("--epochs", cfg.epochs, "training epochs")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--batch", cfg.batch, "crops per step")->check(CLI::Range(2, 4096))->capture_default_str();
  app.add_option("--lr", cfg.lr, "Adam learning rate (cosine decay)")->capture_default_str();
  app.add_option("--weight-decay", cfg.weight_decay, "L2 weight decay")->capture_default_str();
  app.add_option("--jitter", cfg.jitter, "box jitter (fraction of the box size)")->capture_default_str();
  app.add_option("--brightness", cfg.brightness, "brightness jitter (fraction)")->capture_default_str();
  app.add_option("--seed", cfg.seed, "initialisation and shuffling seed")->capture_default_str();
  app.add_option("--stem", cnn.stem_channels, "stem channels")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--blocks", channels, "channels of the residual blocks (strides 2,2,2,1,1,...)")
      ->capture_default_str();
  app.add_option("--crop-size", cnn.crop_size, "crop input size")->capture_default_str();
  app.add_option("--scene-size", cnn.scene_size, "scene input size")->capture_default_str();
  app.add_flag("--no-furniture", no_furniture, "train on object crops only");
  std::string rescale_from;
  app.add_option("--copy-with-scene-size", rescale_from,
                 "no training: copy this trained checkpoint to --out with scenes at --scene-size")
      ->check(CLI::ExistingFile);
  app.add_option("--threads", threads, "BLAS threads")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--log-level", level, "debug, info, warn, error")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    log::set_level(log::parse_level(level));
    if (!rescale_from.empty()) {
      write_backbone_with_scene_size(rescale_from, out, cnn.scene_size);
      std::cout << "{\"out\": \"" << out << "\", \"scene_size\": " << cnn.scene_size << ", \"id\": \""
                << NativeBackbone::load(out)->id() << "\"}\n";
      return 0;
    }
    nn::set_gemm_threads(threads);
    cnn.blocks.clear();
    std::stringstream ss(channels);
    for (std::string item; std::getline(ss, item, ',');) {
      const nn::Index stride = cnn.blocks.size() < 3 ? 2 : 1;
      cnn.blocks.push_back({std::stoll(item), stride});
    }
    cnn.validate();

    const auto t0 = std::chrono::steady_clock::now();
    if (data_dir.empty()) throw std::invalid_argument("--data is required to train (see --help)");
    const data::Dataset ds = data::load_dataset(data_dir);
    const CropLabels labels = crop_labels(ds);
    DatasetCropOptions opt;
    opt.furniture = !no_furniture;
    const CropSet train = dataset_crops(ds, {data::Split::kTrain}, labels, opt);
    const CropSet held = dataset_crops(ds, {data::Split::kVal}, labels, opt);
    const CropSet test = dataset_crops(ds, {data::Split::kTest}, labels, opt);
    log::info("crops: train ", train.examples.size(), " (", train.images.size(), " images), held-out (val) ",
              held.examples.size(), ", test ", test.examples.size(), "; ", labels.kinds.size(), " kinds, ",
              labels.colours.size(), " colours");

    CropClassifier model(cnn, labels.kinds, labels.colours, Normalization::centred(), cfg.seed);
    const auto history = train_classifier(model, train, held, cfg, [](const EpochStats& e) {
      log::info("epoch ", e.epoch, ": loss ", e.loss, ", train kind ", e.train.kind, " colour ",
                e.train.colour, ", held-out kind ", e.held_out.kind, " colour ", e.held_out.colour, ", ",
                e.samples_per_second, " samples/s");
    });
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    nlohmann::json record;
    std::string command;
    for (int i = 0; i < argc; ++i) command += (i ? " " : "") + std::string(argv[i]);
    record["command"] = command;
    record["data_hash"] = util::hex64(dataset_hash(ds));
    record["epochs"] = cfg.epochs;
    record["train_crops"] = train.examples.size();
    record["seconds"] = seconds;
    record["final_loss"] = history.back().loss;
    record["val"] = split_accuracy(model, held, labels.object_kinds);
    record["test"] = split_accuracy(model, test, labels.object_kinds);
    model.save(out, record.dump());
    record["out"] = out;
    std::cout << record.dump(2) << "\n";
  } catch (const std::exception& e) {
    std::cerr << "aben-backbone-train: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
