#pragma once
// A tiny data set (the simulator's library at a few images), a tiny randomly initialised native
// backbone saved as a checkpoint, and its feature table: what every training test starts from.
#include <unistd.h>

#include <filesystem>
#include <string>

#include "aben/data/dataset.hpp"
#include "aben/data/simulated_dataset.hpp"
#include "aben/train/app.hpp"
#include "aben/vision/backbone_trainer.hpp"

namespace aben::train::testing {

namespace fs = std::filesystem;

inline fs::path temp_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("aben_train_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

struct TinyWorld {
  fs::path root;
  fs::path data_dir, backbone;
  data::Dataset ds;
  FeatureTable features;

  explicit TinyWorld(const std::string& name, int images = 16) {
    root = temp_dir(name);
    data_dir = root / "data";
    data::SimulationConfig sc;
    sc.seed = 11;
    sc.images = images;
    sc.threads = 1;
    data::simulate_dataset(sc, data_dir);
    ds = data::load_dataset(data_dir);
    vision::NativeCnnConfig cnn;
    cnn.stem_channels = 4;
    cnn.blocks = {{8, 2}, {8, 2}};
    cnn.scene_size = 32;
    cnn.crop_size = 16;
    vision::CropClassifier classifier(cnn, ds.object_kinds(), ds.colours(), vision::Normalization::centred(),
                                      5);
    backbone = root / "backbone.ckpt";
    classifier.save(backbone);
    FeatureSourceOptions fo;
    fo.backbone.path = backbone;
    fo.cache = root / "features.bin";
    features = load_feature_table(ds, fo);
  }
  ~TinyWorld() { fs::remove_all(root); }

  TrainOptions options(const std::string& out) const {
    TrainOptions o;
    o.out_dir = root / out;
    o.preset = "tiny";
    o.epochs = 2;
    o.batch_size = 8;
    o.vocab_size = 200;
    o.progress = false;
    o.seed = 3;
    return o;
  }

  // Trains `epochs` epochs into <root>/<out> (best.ckpt, last.ckpt, train_log.csv) and returns
  // the options of that run.
  TrainOptions trained_run(const std::string& out, int epochs = 1) const {
    TrainOptions o = options(out);
    o.epochs = epochs;
    Trainer(ds, features, o).run();
    return o;
  }
};

}  // namespace aben::train::testing
