#pragma once
// aben's native backbone: a compact ResNet-style CNN built from common/nn layers, the stand-in
// for ImageNet-pre-trained ResNet-50 (which cannot be downloaded here).
//
//   stem   conv3x3 s2 (3 -> stem) - BN - ReLU
//   blocks basic residual blocks (He et al. 2016): conv3x3 s - BN - ReLU - conv3x3 - BN,
//          plus the shortcut (identity, or conv1x1 s - BN when the shape changes), then ReLU
// Default: stem 32, blocks (64, s2) (128, s2) (128, s2) (128, s1): total stride 16, so a
// 112x112 scene gives the paper's 7x7 map (128 channels) and a 64x64 crop a 4x4 map.
// Convolutions before a BN have no bias. Parameter names: "<name>.stem.conv.weight",
// "<name>.block<i>.conv1.weight", "<name>.block<i>.bn2.running_mean", ...
//
// Contract (the nn core's): forward(x, in, training, &cache) keeps what backward needs in the
// caller's cache; backward(dy, cache) ACCUMULATES parameter gradients and returns dL/dx.
// training = true uses batch statistics in BN (and updates the running ones).
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "aben/nn/batchnorm.hpp"
#include "aben/nn/conv.hpp"
#include "aben/nn/params.hpp"

namespace aben::vision {

template <typename T>
class ResidualBlock {
 public:
  struct Cache {
    typename nn::Conv2d<T>::Cache conv1, conv2, proj;
    typename nn::BatchNorm<T>::Cache bn1, bn2, bnp;
    nn::Mat<T> h1;  // (C_out, Ho*Wo*B) ReLU output after bn1
    nn::Mat<T> y;   // (C_out, Ho*Wo*B) block output (after the final ReLU)
  };

  ResidualBlock(nn::ParamStore<T>& store, const std::string& name, nn::Index in_channels,
                nn::Index out_channels, nn::Index stride);

  nn::Spatial output_size(nn::Spatial in) const { return conv1_.output_size(in); }
  // x (C_in, H*W*B) -> (C_out, Ho*Wo*B).
  nn::Mat<T> forward(const nn::Mat<T>& x, nn::Spatial in, bool training, Cache* cache = nullptr);
  nn::Mat<T> backward(const nn::Mat<T>& dy, const Cache& cache);

  bool has_projection() const { return proj_.has_value(); }
  nn::Index in_channels() const { return conv1_.in_channels(); }
  nn::Index out_channels() const { return conv1_.out_channels(); }
  // FLOPs (multiply-adds x 2) of one forward for one sample of size `in`.
  double flops(nn::Spatial in) const;

 private:
  nn::Conv2d<T> conv1_, conv2_;
  nn::BatchNorm<T> bn1_, bn2_;
  std::optional<nn::Conv2d<T>> proj_;  // shortcut projection when the shape changes
  std::optional<nn::BatchNorm<T>> bnp_;
};

struct BlockSpec {
  nn::Index channels = 64;
  nn::Index stride = 1;
  friend bool operator==(const BlockSpec&, const BlockSpec&) = default;
};

struct NativeCnnConfig {
  nn::Index stem_channels = 32;
  std::vector<BlockSpec> blocks{{64, 2}, {128, 2}, {128, 2}, {128, 1}};
  int scene_size = 112;  // scene input (square), gives scene_size / stride() map
  int crop_size = 64;    // target / source crop input (square)

  nn::Index out_channels() const { return blocks.empty() ? stem_channels : blocks.back().channels; }
  nn::Index stride() const;  // 2 * product of block strides
  // Throws std::invalid_argument naming the field on a non-positive channel, stride or size.
  void validate() const;
  nlohmann::json to_json() const;
  static NativeCnnConfig from_json(const nlohmann::json& j);  // throws std::invalid_argument
  friend bool operator==(const NativeCnnConfig&, const NativeCnnConfig&) = default;
};

template <typename T>
class NativeCnn {
 public:
  struct Cache {
    typename nn::Conv2d<T>::Cache stem_conv;
    typename nn::BatchNorm<T>::Cache stem_bn;
    nn::Mat<T> stem_y;  // (stem, H/2*W/2*B) stem output (after ReLU)
    std::vector<typename ResidualBlock<T>::Cache> blocks;
  };

  NativeCnn(nn::ParamStore<T>& store, const std::string& name, const NativeCnnConfig& config);

  const NativeCnnConfig& config() const { return config_; }
  nn::Spatial output_size(nn::Spatial in) const;
  // x (3, H*W*B) normalised RGB -> feature map (C, h*w*B), h, w = output_size(in).
  nn::Mat<T> forward(const nn::Mat<T>& x, nn::Spatial in, bool training, Cache* cache = nullptr);
  // dy (C, h*w*B) -> dL/dx (3, H*W*B); accumulates every parameter gradient.
  nn::Mat<T> backward(const nn::Mat<T>& dy, const Cache& cache);

  std::vector<ResidualBlock<T>>& blocks() { return blocks_; }
  // FLOPs of one forward for one sample of size `in`.
  double flops(nn::Spatial in) const;

 private:
  NativeCnnConfig config_;
  nn::Conv2d<T> stem_conv_;
  nn::BatchNorm<T> stem_bn_;
  std::vector<ResidualBlock<T>> blocks_;
};

}  // namespace aben::vision
