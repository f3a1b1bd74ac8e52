#pragma once
// Pre-training of the native backbone: the stand-in for ImageNet pre-training. The CNN with
// global average pooling and two softmax heads (object kind, colour) learns to classify object
// crops; afterwards only the CNN is kept and frozen (NativeBackbone).
//
// The trainer takes crops and labels (CropSet), not the simulator: the tools build a CropSet
// from a data set (every object and piece of furniture of every image), tests draw shapes.
// Loss = CE(kind) + CE(colour) (token means over the batch; label -1 = unknown, no loss).
// Augmentation per crop: box jitter (each edge moves by U(-jitter, jitter) x the box size),
// brightness (pixels x U(1 - b, 1 + b)) and a horizontal flip with probability 1/2.
// Optimiser: Adam (nn/adam.hpp) with a cosine learning-rate decay to lr * lr_final.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "aben/nn/adam.hpp"
#include "aben/nn/linear.hpp"
#include "aben/nn/params.hpp"
#include "aben/nn/rng.hpp"
#include "aben/util/box.hpp"
#include "aben/vision/native_cnn.hpp"
#include "aben/vision/preprocess.hpp"

namespace aben::vision {

struct CropExample {
  int image = -1;  // index into CropSet::images
  Box box;
  int kind = -1;    // index into the kind labels, -1 = unknown
  int colour = -1;  // index into the colour labels, -1 = unknown
};

struct CropSet {
  std::vector<cv::Mat> images;  // RGB CV_8UC3
  std::vector<CropExample> examples;
  // Throws std::invalid_argument naming the example when an image index or a label is out of
  // range or an image is not RGB8 (boxes are checked when cropped).
  void validate(int kinds, int colours) const;
};

struct TrainConfig {
  int epochs = 8;
  int batch = 32;
  double lr = 2e-3;
  double lr_final = 0.05;  // cosine decay to lr * lr_final at the last step
  double beta1 = 0.9, beta2 = 0.999;
  double weight_decay = 1e-4;
  double jitter = 0.08;
  double brightness = 0.25;
  bool flip = true;
  std::uint64_t seed = 1;
  bool progress = true;  // progress bar on stderr
};

struct Accuracy {
  double kind = 0, colour = 0;  // fractions over the examples with a label
  std::int64_t kind_count = 0, colour_count = 0;
};

struct EpochStats {
  int epoch = 0;      // 1-based
  double loss = 0;    // mean training loss of the epoch
  Accuracy train;     // on the augmented training batches
  Accuracy held_out;  // on the held-out set (no augmentation)
  double seconds = 0;
  double samples_per_second = 0;
};

// The native CNN + GAP + two linear heads, all in one ParamStore: "backbone.*", "head.kind.*",
// "head.colour.*".
class CropClassifier {
 public:
  CropClassifier(const NativeCnnConfig& config, std::vector<std::string> kinds,
                 std::vector<std::string> colours, const Normalization& norm = Normalization::centred(),
                 std::uint64_t seed = 1);

  const NativeCnnConfig& config() const { return config_; }
  const InputSpec& input_spec() const { return spec_; }
  const std::vector<std::string>& kinds() const { return kinds_; }
  const std::vector<std::string>& colours() const { return colours_; }
  nn::ParamStore<float>& store() { return *store_; }

  struct Logits {
    nn::Mat<float> kind;    // (K, B)
    nn::Mat<float> colour;  // (C, B)
  };
  // x (3, H*W*B) at input_spec() size.
  Logits forward(const nn::Mat<float>& x, bool training);
  // One optimiser step on a batch; returns the loss and adds correct counts to `acc`.
  double train_step(const nn::Mat<float>& x, const std::vector<int>& kinds, const std::vector<int>& colours,
                    nn::Adam<float>& adam, Accuracy* acc = nullptr);
  // Predicted labels of every example (no augmentation), in batches.
  void predict(const CropSet& set, std::vector<int>* kinds, std::vector<int>* colours, int batch = 64);
  Accuracy evaluate(const CropSet& set, int batch = 64);

  // Writes the nn checkpoint NativeBackbone::load reads; `record` (JSON text or empty) is
  // stored under "trained".
  void save(const std::filesystem::path& path, const std::string& record = {}) const;

 private:
  NativeCnnConfig config_;
  InputSpec spec_;
  std::vector<std::string> kinds_, colours_;
  std::unique_ptr<nn::ParamStore<float>> store_;
  std::unique_ptr<NativeCnn<float>> cnn_;
  std::unique_ptr<nn::Linear<float>> kind_head_, colour_head_;
};

// Augmented crops of `examples` (indices into set.examples) packed at `spec`: (3, H*W*B).
nn::Mat<float> augmented_batch(const CropSet& set, const std::vector<std::size_t>& examples,
                               const InputSpec& spec, const TrainConfig& config, nn::Rng& rng);

// Trains for config.epochs; calls on_epoch after each epoch (after the held-out evaluation when
// held_out has examples). Returns the stats of every epoch.
std::vector<EpochStats> train_classifier(CropClassifier& model, const CropSet& train, const CropSet& held_out,
                                         const TrainConfig& config,
                                         const std::function<void(const EpochStats&)>& on_epoch = {});

}  // namespace aben::vision
