#include "aben/vision/native_backbone.hpp"

#include <algorithm>

#include "aben/nn/checkpoint.hpp"
#include "aben/nn/pooling.hpp"
#include "aben/util/hash.hpp"

namespace aben::vision {

nlohmann::json normalization_to_json(const Normalization& n) { return {{"mean", n.mean}, {"std", n.std}}; }

Normalization normalization_from_json(const nlohmann::json& j) {
  Normalization n;
  try {
    n.mean = j.at("mean").get<std::array<float, 3>>();
    n.std = j.at("std").get<std::array<float, 3>>();
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(std::string("normalisation JSON: ") + e.what());
  }
  for (float s : n.std)
    if (!(s > 0)) throw std::invalid_argument("normalisation JSON: std must be positive");
  return n;
}

std::string native_backbone_id(const NativeCnnConfig& config, const Normalization& norm,
                               const nn::ParamStore<float>& store, const std::string& prefix) {
  std::string bytes = config.to_json().dump() + normalization_to_json(norm).dump();
  for (const auto& e : store.entries()) {
    if (e.name.rfind(prefix, 0) != 0) continue;
    bytes += e.name;
    const float* p = (e.trainable ? store.values() : store.buffers()) + e.offset;
    bytes.append(reinterpret_cast<const char*>(p), static_cast<std::size_t>(e.size()) * sizeof(float));
  }
  return "native-cnn@" + util::hex64(util::fnv1a64(bytes.data(), bytes.size()));
}

void write_backbone_with_scene_size(const std::filesystem::path& in, const std::filesystem::path& out,
                                    int scene_size) {
  (void)NativeBackbone::load(in);  // a readable native backbone, or a clear error
  nn::Checkpoint ckpt = nn::read_checkpoint(in.string());
  nlohmann::json cfg = nlohmann::json::parse(ckpt.config);
  NativeCnnConfig cnn = NativeCnnConfig::from_json(cfg.at("cnn"));
  const int was = cnn.scene_size;
  cnn.scene_size = scene_size;
  cnn.validate();
  cfg["cnn"] = cnn.to_json();
  cfg["scene_size_changed"] = {{"from", was}, {"to", scene_size}, {"source", in.filename().string()}};
  ckpt.config = cfg.dump();
  nn::write_checkpoint(out.string(), ckpt);
}

NativeBackbone::NativeBackbone(const NativeCnnConfig& config, const Normalization& norm, std::uint64_t seed)
    : config_(config),
      scene_spec_{config.scene_size, config.scene_size, norm},
      crop_spec_{config.crop_size, config.crop_size, norm},
      store_(std::make_unique<nn::ParamStore<float>>(seed)),
      cnn_(std::make_unique<NativeCnn<float>>(*store_, kNativeBackbonePrefix, config)) {
  checkpoint_config_ = {
      {"type", kNativeBackboneType}, {"cnn", config.to_json()}, {"norm", normalization_to_json(norm)}};
  refresh_id();
}

void NativeBackbone::refresh_id() {
  id_ = native_backbone_id(config_, scene_spec_.norm, *store_, std::string(kNativeBackbonePrefix) + ".");
}

std::unique_ptr<NativeBackbone> NativeBackbone::load(const std::filesystem::path& path) {
  const nn::Checkpoint ckpt = nn::read_checkpoint(path.string());
  nlohmann::json cfg;
  try {
    cfg = nlohmann::json::parse(ckpt.config);
  } catch (const nlohmann::json::exception& e) {
    throw nn::CheckpointError(path.string() + ": configuration is not valid JSON: " + e.what());
  }
  if (!cfg.is_object() || cfg.value("type", std::string()) != kNativeBackboneType)
    throw nn::CheckpointError(path.string() +
                              ": not a native backbone checkpoint (config \"type\" must be \"" +
                              std::string(kNativeBackboneType) + "\")");
  NativeCnnConfig cnn;
  Normalization norm;
  try {
    cnn = NativeCnnConfig::from_json(cfg.at("cnn"));
    norm = normalization_from_json(cfg.at("norm"));
  } catch (const std::exception& e) {
    throw nn::CheckpointError(path.string() + ": " + e.what());
  }
  auto bb = std::make_unique<NativeBackbone>(cnn, norm);
  // The checkpoint also holds the pre-training heads: extra tensors are expected.
  nn::load_store_from_checkpoint<float>(ckpt, *bb->store_, nullptr, /*allow_extra=*/true);
  bb->checkpoint_config_ = std::move(cfg);
  bb->refresh_id();
  return bb;
}

Features NativeBackbone::forward_tensor(const nn::Mat<float>& x, InputKind kind) {
  const nn::Spatial in = input_spec(kind).spatial();
  nn::require(x.rows() == 3 && x.cols() % in.pixels() == 0, "NativeBackbone forward",
              std::string("expected a (3, ") + std::to_string(in.pixels()) + "*B) " + input_kind_name(kind) +
                  " tensor, got " + nn::shape_of(x));
  const nn::Index batch = x.cols() / in.pixels();
  const nn::Spatial out = cnn_->output_size(in);
  Features f;
  f.size = out;
  f.map.resize(channels(), out.pixels() * batch);
  // Chunks of at most max_batch_ samples and kChunkPixels input pixels: larger im2col matrices
  // fall out of the caches (a batch of 32 scenes in one call runs at a fifth of the speed).
  constexpr nn::Index kChunkPixels = 64 * 64 * 32;
  const nn::Index chunk = std::max<nn::Index>(1, std::min<nn::Index>(max_batch_, kChunkPixels / in.pixels()));
  for (nn::Index b0 = 0; b0 < batch; b0 += chunk) {
    const nn::Index nb = std::min<nn::Index>(chunk, batch - b0);
    const nn::Mat<float> xb = x.middleCols(b0 * in.pixels(), nb * in.pixels());
    f.map.middleCols(b0 * out.pixels(), nb * out.pixels()) = cnn_->forward(xb, in, /*training=*/false);
  }
  f.pooled = nn::global_avg_pool_forward<float>(f.map, out.pixels());
  return f;
}

}  // namespace aben::vision
