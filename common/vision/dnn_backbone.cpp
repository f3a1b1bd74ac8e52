#include "aben/vision/dnn_backbone.hpp"

#include <algorithm>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include "aben/nn/checkpoint.hpp"
#include "aben/nn/pooling.hpp"
#include "aben/util/hash.hpp"
#include "aben/vision/native_backbone.hpp"

namespace aben::vision {

namespace {
std::string read_bytes(const std::filesystem::path& p, const std::string& what) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error("DnnBackbone: cannot open the " + what + " file " + p.string());
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A blob (B, C, h, w) or (B, C) -> shape (C, h, w) per sample.
void blob_shape(const cv::Mat& out, const std::string& layer, nn::Index* b, nn::Index* c, nn::Spatial* s) {
  if (out.dims == 4) {
    *b = out.size[0];
    *c = out.size[1];
    *s = {out.size[2], out.size[3]};
  } else if (out.dims == 2) {
    *b = out.size[0];
    *c = out.size[1];
    *s = {1, 1};
  } else {
    throw std::invalid_argument("DnnBackbone: layer '" + layer + "' gives a " + std::to_string(out.dims) +
                                "-D blob; expected (B, C, h, w) or (B, C)");
  }
}
}  // namespace

DnnBackbone::DnnBackbone(const DnnBackboneConfig& config)
    : config_(config),
      scene_spec_{config.scene_size, config.scene_size, config.norm},
      crop_spec_{config.crop_size, config.crop_size, config.norm} {
  if (config.scene_size <= 0 || config.crop_size <= 0)
    throw std::invalid_argument("DnnBackbone: scene_size and crop_size must be positive");
  std::string bytes = read_bytes(config.model, "model");
  if (!config.config.empty()) bytes += read_bytes(config.config, "network configuration");
  try {
    net_ = cv::dnn::readNet(config.model.string(), config.config.string());
  } catch (const cv::Exception& e) {
    throw std::runtime_error("DnnBackbone: OpenCV cannot read " + config.model.string() +
                             (config.config.empty() ? std::string() : " with " + config.config.string()) +
                             ": " + e.what());
  }
  if (net_.empty())
    throw std::runtime_error("DnnBackbone: OpenCV read an empty network from " + config.model.string());
  net_.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  net_.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  if (config.layer.empty()) {
    const auto outs = net_.getUnconnectedOutLayersNames();
    if (outs.empty())
      throw std::runtime_error("DnnBackbone: " + config.model.string() + " has no output layer");
    output_ = outs.back();
  } else {
    const auto names = net_.getLayerNames();
    if (std::find(names.begin(), names.end(), config.layer) == names.end()) {
      std::string some;
      for (std::size_t i = 0; i < names.size() && i < 12; ++i) some += (i ? ", " : "") + names[i];
      throw std::invalid_argument("DnnBackbone: " + config.model.string() + " has no layer '" + config.layer +
                                  "' (it has " + std::to_string(names.size()) + " layers: " + some +
                                  (names.size() > 12 ? ", ..." : "") + ")");
    }
    output_ = config.layer;
  }
  // Probe the output shapes with a blank image of each size.
  for (InputKind kind : {InputKind::kScene, InputKind::kCrop}) {
    const InputSpec& spec = input_spec(kind);
    const cv::Mat out = run(nn::Mat<float>::Zero(3, static_cast<nn::Index>(spec.width) * spec.height), spec);
    nn::Index b = 0, c = 0;
    nn::Spatial s;
    blob_shape(out, output_, &b, &c, &s);
    if (kind == InputKind::kScene) {
      scene_map_ = s;
      channels_ = c;
    } else {
      crop_map_ = s;
      if (c != channels_)
        throw std::invalid_argument("DnnBackbone: layer '" + output_ + "' gives " +
                                    std::to_string(channels_) + " channels for scenes but " +
                                    std::to_string(c) + " for crops");
    }
  }
  bytes += output_ + "|" + std::to_string(config.scene_size) + "|" + std::to_string(config.crop_size) + "|" +
           normalization_to_json(config.norm).dump() + (config.bgr_input ? "|bgr" : "|rgb");
  id_ = config.name + ":" + config.model.filename().string() + ":" + output_ + "@" +
        util::hex64(util::fnv1a64(bytes.data(), bytes.size()));
}

std::vector<std::string> DnnBackbone::layer_names() const { return net_.getLayerNames(); }

cv::Mat DnnBackbone::run(const nn::Mat<float>& x, const InputSpec& spec) {
  const nn::Index pixels = static_cast<nn::Index>(spec.width) * spec.height;
  nn::require(x.rows() == 3 && x.cols() > 0 && x.cols() % pixels == 0, "DnnBackbone forward",
              "expected a (3, " + std::to_string(pixels) + "*B) tensor, got " + nn::shape_of(x));
  const int batch = static_cast<int>(x.cols() / pixels);
  const int sizes[4] = {batch, 3, spec.height, spec.width};
  cv::Mat blob(4, sizes, CV_32F);
  auto* dst = blob.ptr<float>();
  for (int b = 0; b < batch; ++b)
    for (int c = 0; c < 3; ++c) {
      const int src_c = config_.bgr_input ? 2 - c : c;
      float* plane = dst + (static_cast<std::size_t>(b) * 3 + c) * pixels;
      for (nn::Index p = 0; p < pixels; ++p) plane[p] = x(src_c, b * pixels + p);
    }
  try {
    net_.setInput(blob);
    return net_.forward(output_).clone();
  } catch (const cv::Exception& e) {
    throw std::runtime_error("DnnBackbone: forward of " + config_.model.string() + " to layer '" + output_ +
                             "' failed: " + e.what());
  }
}

Features DnnBackbone::forward_tensor(const nn::Mat<float>& x, InputKind kind) {
  const cv::Mat out = run(x, input_spec(kind));
  nn::Index b = 0, c = 0;
  nn::Spatial s;
  blob_shape(out, output_, &b, &c, &s);
  const nn::Index pixels = s.pixels();
  Features f;
  f.size = s;
  f.map.resize(c, pixels * b);
  const float* src = out.ptr<float>();
  // NCHW: src[((b*C + c)*h + y)*w + x] -> map(c, b*h*w + y*w + x).
  for (nn::Index bi = 0; bi < b; ++bi)
    for (nn::Index ci = 0; ci < c; ++ci) {
      const float* plane = src + (bi * c + ci) * pixels;
      for (nn::Index p = 0; p < pixels; ++p) f.map(ci, bi * pixels + p) = plane[p];
    }
  f.pooled = nn::global_avg_pool_forward<float>(f.map, pixels);
  return f;
}

}  // namespace aben::vision
