#pragma once
// The feature cache: backbone features of a whole data set, computed once and reused by
// training and evaluation.
//   per sample: target pooled (C), source pooled (C)          — the encoder's crops
//   per image:  scene map (C, h*w), shared by its samples      — v_f of the visual attention branch
// load_or_build() reads the cache file when its header records the same backbone id and the
// same hash of the data set's annotation file; otherwise (missing file, other backbone,
// changed data) it computes the features — logging why — and rewrites the file. A file that
// is not a feature cache, is truncated, or fails its checksum throws FeatureCacheError naming
// the file and the problem (it is never silently overwritten: delete it, or pass rebuild).
//
// The file is aben's one container (nn/checkpoint.hpp: checksum, bounds-checked reading,
// atomic writes). Its configuration is the header JSON: "format": "aben-feature-cache",
// "version", the backbone id, the data hash, C, h, w, the sample ids, the image ids and each
// sample's image index. Its tensors are "target" (C, N), "source" (C, N) and "scenes"
// (C, h*w*I). A cache of version 1 (its own "ABENFEAT" container) is rebuilt by load_or_build.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "aben/data/dataset.hpp"
#include "aben/nn/checkpoint.hpp"
#include "aben/nn/tensor.hpp"
#include "aben/vision/backbone.hpp"

namespace aben::features {

inline constexpr std::uint32_t kFeatureCacheVersion = 2;  // of the header; the container has its own

// A feature cache file is a checkpoint container, so its errors are container errors.
struct FeatureCacheError : nn::CheckpointError {
  using nn::CheckpointError::CheckpointError;
};

struct FeatureCache {
  std::string backbone_id;
  std::uint64_t data_hash = 0;
  nn::Index channels = 0;
  nn::Spatial scene_size;                  // h, w of a scene map
  std::vector<std::string> sample_ids;     // Dataset::samples() order
  std::vector<std::string> image_ids;      // Dataset::images() order
  std::vector<std::int32_t> sample_image;  // sample -> image index
  nn::Mat<float> target;                   // (C, N) pooled target crop features
  nn::Mat<float> source;                   // (C, N) pooled source crop features
  nn::Mat<float> scenes;                   // (C, h*w*I) scene maps, image i in columns i*h*w ...

  std::size_t size() const { return sample_ids.size(); }
  // Columns of sample i: target (C, 1), source (C, 1), its image's scene map (C, h*w).
  auto target_of(std::size_t i) const { return target.col(static_cast<nn::Index>(i)); }
  auto source_of(std::size_t i) const { return source.col(static_cast<nn::Index>(i)); }
  auto scene_of(std::size_t i) const {
    return scenes.middleCols(static_cast<nn::Index>(sample_image.at(i)) * scene_size.pixels(),
                             scene_size.pixels());
  }
  std::optional<std::size_t> index_of(const std::string& sample_id) const;
};

struct FeatureCacheOptions {
  bool progress = true;  // progress bar on stderr
  bool rebuild = false;  // ignore (and overwrite) any existing file, even a corrupt one
  int batch = 32;        // crops per backbone call
};

// FNV-1a 64 of the data set's annotation file (DIR/annotations.json). Throws
// FeatureCacheError naming the file when it cannot be read.
std::uint64_t dataset_hash(const data::Dataset& dataset);

// Computes every feature: one thread decodes and crops images while the calling thread runs
// the backbone (which itself uses both cores through BLAS / OpenCV).
FeatureCache build_feature_cache(const data::Dataset& dataset, vision::Backbone& backbone,
                                 const FeatureCacheOptions& options = {});

void write_feature_cache(const FeatureCache& cache, const std::filesystem::path& path);
// Reads and checks a whole file; throws FeatureCacheError.
FeatureCache read_feature_cache(const std::filesystem::path& path);
// Reads only the header (backbone id, data hash, sizes; no feature arrays, no checksum).
FeatureCache read_feature_cache_header(const std::filesystem::path& path);

// "features_<backbone id>.bin" with every character outside [A-Za-z0-9@._-] replaced by '_': an
// OpenCV DNN id holds the layer name ("onnx_node!/layer4/...") and must not make folders.
std::string default_cache_file_name(const std::string& backbone_id);

FeatureCache load_or_build(const data::Dataset& dataset, vision::Backbone& backbone,
                           const std::filesystem::path& path, const FeatureCacheOptions& options = {});

}  // namespace aben::features
