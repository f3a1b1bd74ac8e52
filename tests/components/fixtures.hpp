#pragma once
// Shared fixtures of the component tests (unit tests here, integration tests in
// tests/pipeline): a tiny simulated data set, a tiny native backbone checkpoint (random
// weights, the real file format) and a tiny ABEN model file trained on nothing (random
// weights, the real file format, the extras a trained model carries).
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "aben/data/dataset.hpp"
#include "aben/data/simulated_dataset.hpp"
#include "aben/model/aben.hpp"
#include "aben/model/model_bundle.hpp"
#include "aben/nn/params.hpp"
#include "aben/text/vocab.hpp"
#include "aben/text/wordpiece_trainer.hpp"
#include "aben/vision/backbone_trainer.hpp"
#include "aben/vision/native_backbone.hpp"

namespace aben::testing {

// The folders temp_dir made in this process, removed when it exits unless ABEN_KEEP_TEST_DIRS=1
// (a failed pipeline test prints its processes' logs itself, PipelineTest::TearDown).
class TempDirs {
 public:
  static TempDirs& instance() {
    static TempDirs dirs;
    return dirs;
  }
  void add(const std::filesystem::path& p) { paths_.push_back(p); }
  ~TempDirs() {
    const char* keep = std::getenv("ABEN_KEEP_TEST_DIRS");
    if (keep && std::string(keep) == "1") return;
    for (const auto& p : paths_) {
      std::error_code ignored;  // a destructor does not throw
      std::filesystem::remove_all(p, ignored);
    }
  }

 private:
  std::vector<std::filesystem::path> paths_;
};

inline std::filesystem::path temp_dir(const std::string& name) {
  auto p = std::filesystem::temp_directory_path() / ("aben-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::create_directories(p);
  TempDirs::instance().add(p);
  return p;
}

inline void make_dataset(const std::filesystem::path& dir, int images) {
  data::SimulationConfig cfg;
  cfg.images = images;
  cfg.threads = 1;
  data::simulate_dataset(cfg, dir);
}

// 6 images (about 20 samples, 2 in the test split), made on first use.
inline const std::filesystem::path& tiny_dataset() {
  static const std::filesystem::path dir = [] {
    auto d = temp_dir("components-data");
    make_dataset(d, 6);
    return d;
  }();
  return dir;
}

// 8 channels, a 4x4 scene map from 64x64 scenes, 32x32 crops.
inline vision::NativeCnnConfig tiny_cnn() {
  vision::NativeCnnConfig c;
  c.stem_channels = 4;
  c.blocks = {{8, 2}, {8, 2}, {8, 2}};
  c.scene_size = 64;
  c.crop_size = 32;
  return c;
}

inline std::filesystem::path make_tiny_backbone(const std::filesystem::path& path, const data::Dataset& ds,
                                                std::uint64_t seed = 7) {
  vision::CropClassifier net(tiny_cnn(), ds.object_kinds(), ds.colours(), vision::Normalization::centred(),
                             seed);
  net.save(path);
  return path;
}

// A tiny-preset ABEN for the backbone at `backbone_path`, with a WordPiece vocabulary learned
// on the data set's references and its relation statistics.
inline std::filesystem::path make_tiny_model(const std::filesystem::path& path,
                                             const std::filesystem::path& backbone_path,
                                             const data::Dataset& ds, std::uint64_t seed = 3,
                                             const std::string& architecture = "aben") {
  const auto bb = vision::NativeBackbone::load(backbone_path);
  std::vector<std::string> refs;
  for (const auto& s : ds.samples()) refs.insert(refs.end(), s.references.begin(), s.references.end());
  text::WordpieceTrainerOptions vo;
  vo.vocab_size = 300;
  const text::Vocabulary vocab = text::train_wordpiece(refs, vo);
  const text::SpecialIds sp = text::special_ids(vocab);
  model::AbenConfig cfg = model::AbenConfig::preset("tiny");
  cfg.architecture = architecture;
  cfg.fit_backbone(bb->channels(), bb->map_size(vision::InputKind::kScene));
  cfg.fit_vocabulary(vocab.size(), sp);
  nn::ParamStore<float> store(seed);
  model::Aben<float> net(cfg, store);
  const model::ModelRecord record{"wordpiece", bb->id(), ds.relation_stats()};
  model::save_model(path, cfg, vocab.tokens(), store, record.to_json());
  return path;
}

// Backbone and model beside the tiny data set, made on first use.
struct TinyModel {
  std::filesystem::path backbone, model;
};
inline const TinyModel& tiny_model() {
  static const TinyModel m = [] {
    const auto ds = data::load_dataset(tiny_dataset());
    const auto dir = temp_dir("components-model");
    TinyModel t;
    t.backbone = make_tiny_backbone(dir / "backbone.ckpt", ds);
    t.model = make_tiny_model(dir / "model.ckpt", t.backbone, ds);
    return t;
  }();
  return m;
}

}  // namespace aben::testing
