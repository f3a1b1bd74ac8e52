#pragma once
// The native CNN (native_cnn.hpp) as a frozen Backbone, and its checkpoint.
//
// Checkpoint (an nn checkpoint, common/nn/checkpoint.hpp): config JSON
//   {"type": "aben-native-backbone", "cnn": NativeCnnConfig, "norm": {"mean": [...], "std": [...]},
//    "kinds": [...], "colours": [...], "trained": {...free-form training record...}}
// tensors "backbone.*" (the CNN, parameters and BN running statistics) and "head.kind.*",
// "head.colour.*" (the pre-training classifier heads, ignored by the Backbone).
// Inputs: scenes cnn.scene_size^2, crops cnn.crop_size^2, normalised with "norm" (RGB).
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "aben/nn/params.hpp"
#include "aben/vision/backbone.hpp"
#include "aben/vision/native_cnn.hpp"

namespace aben::vision {

inline constexpr const char* kNativeBackboneType = "aben-native-backbone";
inline constexpr const char* kNativeBackbonePrefix = "backbone";

nlohmann::json normalization_to_json(const Normalization& n);
Normalization normalization_from_json(const nlohmann::json& j);  // throws std::invalid_argument

class NativeBackbone : public Backbone {
 public:
  // Randomly initialised (deterministic from seed): for tests and benchmarks.
  explicit NativeBackbone(const NativeCnnConfig& config = {},
                          const Normalization& norm = Normalization::centred(), std::uint64_t seed = 1);
  // Reads a checkpoint written by the pre-training (CropClassifier::save). Throws
  // nn::CheckpointError naming the file when it is unreadable, corrupt, of another type, or
  // lacks a backbone tensor.
  static std::unique_ptr<NativeBackbone> load(const std::filesystem::path& path);

  std::string id() const override { return id_; }
  nn::Index channels() const override { return config_.out_channels(); }
  const InputSpec& input_spec(InputKind kind) const override {
    return kind == InputKind::kScene ? scene_spec_ : crop_spec_;
  }
  nn::Spatial map_size(InputKind kind) const override {
    return cnn_->output_size(input_spec(kind).spatial());
  }
  // Inference mode (BN running statistics), in chunks of max_batch() samples.
  Features forward_tensor(const nn::Mat<float>& x, InputKind kind) override;

  const NativeCnnConfig& config() const { return config_; }
  const nlohmann::json& checkpoint_config() const { return checkpoint_config_; }
  int max_batch() const { return max_batch_; }
  void set_max_batch(int b) { max_batch_ = b > 0 ? b : 1; }
  double flops(InputKind kind) const { return cnn_->flops(input_spec(kind).spatial()); }
  // The CNN's weights (tests perturb them); call refresh_id() after changing them.
  nn::ParamStore<float>& store() { return *store_; }
  void refresh_id();

 private:
  NativeCnnConfig config_;
  InputSpec scene_spec_, crop_spec_;
  std::unique_ptr<nn::ParamStore<float>> store_;
  std::unique_ptr<NativeCnn<float>> cnn_;
  nlohmann::json checkpoint_config_;
  std::string id_;
  int max_batch_ = 32;
};

// Writes a copy of the backbone checkpoint `in` to `out` whose scenes enter at scene_size^2:
// the CNN is fully convolutional, so the same weights give a (scene_size / stride)^2 map (and a
// new backbone id). Throws nn::CheckpointError naming the file, std::invalid_argument for a
// size below the CNN's stride.
void write_backbone_with_scene_size(const std::filesystem::path& in, const std::filesystem::path& out,
                                    int scene_size);

// id of a CNN's features: "native-cnn@" + hex of FNV-1a over the config JSON, the
// normalisation and every tensor (names, values) of the store whose name starts with prefix.
std::string native_backbone_id(const NativeCnnConfig& config, const Normalization& norm,
                               const nn::ParamStore<float>& store, const std::string& prefix);

}  // namespace aben::vision
