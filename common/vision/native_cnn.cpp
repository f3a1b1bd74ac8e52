#include "aben/vision/native_cnn.hpp"

#include <nlohmann/json.hpp>
#include <stdexcept>

#include "aben/nn/activations.hpp"

namespace aben::vision {

using nn::Index;
using nn::Mat;
using nn::Spatial;

namespace {
double conv_flops(Index in_c, Index out_c, Index k, Spatial out) {
  return 2.0 * static_cast<double>(out_c) * static_cast<double>(k * k * in_c) *
         static_cast<double>(out.pixels());
}
}  // namespace

template <typename T>
ResidualBlock<T>::ResidualBlock(nn::ParamStore<T>& store, const std::string& name, Index in_channels,
                                Index out_channels, Index stride)
    : conv1_(store, name + ".conv1", in_channels, out_channels, 3, stride, 1, false),
      conv2_(store, name + ".conv2", out_channels, out_channels, 3, 1, 1, false),
      bn1_(store, name + ".bn1", out_channels),
      bn2_(store, name + ".bn2", out_channels) {
  if (stride != 1 || in_channels != out_channels) {
    proj_.emplace(store, name + ".proj", in_channels, out_channels, 1, stride, 0, false);
    bnp_.emplace(store, name + ".bnp", out_channels);
  }
}

template <typename T>
Mat<T> ResidualBlock<T>::forward(const Mat<T>& x, Spatial in, bool training, Cache* cache) {
  const Spatial out = output_size(in);
  Mat<T> h1 = nn::relu_forward<T>(bn1_.forward(conv1_.forward(x, in, cache ? &cache->conv1 : nullptr),
                                               training, cache ? &cache->bn1 : nullptr));
  Mat<T> s = bn2_.forward(conv2_.forward(h1, out, cache ? &cache->conv2 : nullptr), training,
                          cache ? &cache->bn2 : nullptr);
  if (proj_) {
    s += bnp_->forward(proj_->forward(x, in, cache ? &cache->proj : nullptr), training,
                       cache ? &cache->bnp : nullptr);
  } else {
    s += x;
  }
  Mat<T> y = nn::relu_forward<T>(s);
  if (cache) {
    cache->h1 = std::move(h1);
    cache->y = y;
  }
  return y;
}

template <typename T>
Mat<T> ResidualBlock<T>::backward(const Mat<T>& dy, const Cache& cache) {
  const Mat<T> ds = nn::relu_backward<T>(dy, cache.y);
  Mat<T> dh1 = conv2_.backward(bn2_.backward(ds, cache.bn2), cache.conv2);
  Mat<T> dx = conv1_.backward(bn1_.backward(nn::relu_backward<T>(dh1, cache.h1), cache.bn1), cache.conv1);
  if (proj_) {
    dx += proj_->backward(bnp_->backward(ds, cache.bnp), cache.proj);
  } else {
    dx += ds;
  }
  return dx;
}

template <typename T>
double ResidualBlock<T>::flops(Spatial in) const {
  const Spatial out = output_size(in);
  double f =
      conv_flops(in_channels(), out_channels(), 3, out) + conv_flops(out_channels(), out_channels(), 3, out);
  if (proj_) f += conv_flops(in_channels(), out_channels(), 1, out);
  return f;
}

Index NativeCnnConfig::stride() const {
  Index s = 2;
  for (const auto& b : blocks) s *= b.stride;
  return s;
}

void NativeCnnConfig::validate() const {
  auto fail = [](const std::string& what) { throw std::invalid_argument("NativeCnnConfig: " + what); };
  if (stem_channels <= 0) fail("stem_channels must be positive, got " + std::to_string(stem_channels));
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    if (blocks[i].channels <= 0) fail("blocks[" + std::to_string(i) + "].channels must be positive");
    if (blocks[i].stride != 1 && blocks[i].stride != 2)
      fail("blocks[" + std::to_string(i) + "].stride must be 1 or 2");
  }
  if (scene_size < stride()) fail("scene_size " + std::to_string(scene_size) + " is below the total stride");
  if (crop_size < stride()) fail("crop_size " + std::to_string(crop_size) + " is below the total stride");
}

nlohmann::json NativeCnnConfig::to_json() const {
  nlohmann::json b = nlohmann::json::array();
  for (const auto& s : blocks) b.push_back({{"channels", s.channels}, {"stride", s.stride}});
  return {
      {"stem_channels", stem_channels}, {"blocks", b}, {"scene_size", scene_size}, {"crop_size", crop_size}};
}

NativeCnnConfig NativeCnnConfig::from_json(const nlohmann::json& j) {
  NativeCnnConfig c;
  try {
    c.stem_channels = j.at("stem_channels").get<Index>();
    c.blocks.clear();
    for (const auto& b : j.at("blocks"))
      c.blocks.push_back({b.at("channels").get<Index>(), b.at("stride").get<Index>()});
    c.scene_size = j.at("scene_size").get<int>();
    c.crop_size = j.at("crop_size").get<int>();
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(std::string("NativeCnnConfig JSON: ") + e.what());
  }
  c.validate();
  return c;
}

template <typename T>
NativeCnn<T>::NativeCnn(nn::ParamStore<T>& store, const std::string& name, const NativeCnnConfig& config)
    : config_((config.validate(), config)),
      stem_conv_(store, name + ".stem.conv", 3, config.stem_channels, 3, 2, 1, false),
      stem_bn_(store, name + ".stem.bn", config.stem_channels) {
  Index c = config.stem_channels;
  blocks_.reserve(config.blocks.size());
  for (std::size_t i = 0; i < config.blocks.size(); ++i) {
    blocks_.emplace_back(store, name + ".block" + std::to_string(i), c, config.blocks[i].channels,
                         config.blocks[i].stride);
    c = config.blocks[i].channels;
  }
}

template <typename T>
Spatial NativeCnn<T>::output_size(Spatial in) const {
  Spatial s = stem_conv_.output_size(in);
  for (const auto& b : blocks_) s = b.output_size(s);
  return s;
}

template <typename T>
Mat<T> NativeCnn<T>::forward(const Mat<T>& x, Spatial in, bool training, Cache* cache) {
  nn::require(
      x.rows() == 3 && in.pixels() > 0 && x.cols() % in.pixels() == 0, "NativeCnn forward",
      "expected x (3, " + std::to_string(in.h) + "*" + std::to_string(in.w) + "*B), got " + nn::shape_of(x));
  Mat<T> h =
      nn::relu_forward<T>(stem_bn_.forward(stem_conv_.forward(x, in, cache ? &cache->stem_conv : nullptr),
                                           training, cache ? &cache->stem_bn : nullptr));
  Spatial s = stem_conv_.output_size(in);
  if (cache) {
    cache->stem_y = h;
    cache->blocks.resize(blocks_.size());
  }
  for (std::size_t i = 0; i < blocks_.size(); ++i) {
    h = blocks_[i].forward(h, s, training, cache ? &cache->blocks[i] : nullptr);
    s = blocks_[i].output_size(s);
  }
  return h;
}

template <typename T>
Mat<T> NativeCnn<T>::backward(const Mat<T>& dy, const Cache& cache) {
  nn::require(cache.blocks.size() == blocks_.size(), "NativeCnn backward",
              "cache does not come from forward");
  Mat<T> d = dy;
  for (std::size_t i = blocks_.size(); i-- > 0;) d = blocks_[i].backward(d, cache.blocks[i]);
  return stem_conv_.backward(stem_bn_.backward(nn::relu_backward<T>(d, cache.stem_y), cache.stem_bn),
                             cache.stem_conv);
}

template <typename T>
double NativeCnn<T>::flops(Spatial in) const {
  Spatial s = stem_conv_.output_size(in);
  double f = conv_flops(3, config_.stem_channels, 3, s);
  for (const auto& b : blocks_) {
    f += b.flops(s);
    s = b.output_size(s);
  }
  return f;
}

template class ResidualBlock<float>;
template class ResidualBlock<double>;
template class NativeCnn<float>;
template class NativeCnn<double>;

}  // namespace aben::vision
