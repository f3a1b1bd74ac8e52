// FeatureTable from common/vision's feature cache.
#include "aben/train/features.hpp"

#include <stdexcept>

#include "aben/features/feature_cache.hpp"
#include "aben/train/app.hpp"
#include "aben/util/log.hpp"
#include "aben/vision/open_backbone.hpp"

namespace aben::train {

FeatureTable load_feature_table(const data::Dataset& ds, const FeatureSourceOptions& options) {
  const auto& file = options.backbone.path;
  if (file.empty()) throw std::invalid_argument("features: no backbone given (--backbone)");
  if (!std::filesystem::exists(file))
    throw std::invalid_argument("features: backbone file " + file.string() + " does not exist");
  auto backbone = vision::open_backbone(options.backbone);
  const std::filesystem::path path =
      options.cache.empty() ? ds.root() / features::default_cache_file_name(backbone->id()) : options.cache;
  features::FeatureCache cache = features::load_or_build(ds, *backbone, path);
  return feature_table_from_cache(std::move(cache), ds, "feature cache " + path.string());
}

FeatureTable feature_table_from_cache(features::FeatureCache&& cache, const data::Dataset& ds,
                                      const std::string& source) {
  if (cache.size() != ds.samples().size())
    throw std::runtime_error(source + ": " + std::to_string(cache.size()) + " samples, the data set has " +
                             std::to_string(ds.samples().size()));
  for (std::size_t i = 0; i < cache.size(); ++i)
    if (cache.sample_ids[i] != ds.samples()[i].id)
      throw std::runtime_error(source + ": sample " + std::to_string(i) + " is " + cache.sample_ids[i] +
                               ", the data set has " + ds.samples()[i].id);
  FeatureTable t;
  t.backbone_id = cache.backbone_id;
  t.target = std::move(cache.target);
  t.source = std::move(cache.source);
  t.scene = std::move(cache.scenes);
  t.map = cache.scene_size;
  t.scene_index.reserve(cache.sample_image.size());
  for (auto i : cache.sample_image) t.scene_index.push_back(static_cast<std::size_t>(i));
  t.validate(ds.samples().size());
  return t;
}

}  // namespace aben::train
