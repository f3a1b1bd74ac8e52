// The feature cache reader (common/features read_feature_cache, read_feature_cache_header) on
// arbitrary bytes in the checkpoint container (container.hpp). Every rejection must be a
// FeatureCacheError; an accepted cache must be consistent: every sample's columns exist.
#include <string>

#include "aben/features/feature_cache.hpp"
#include "container.hpp"
#include "fuzz_support.hpp"

using namespace aben;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = fuzz::write_scratch("features.bin", fuzz::container_file(fuzz::as_text(data, size)));
  try {
    const features::FeatureCache head = features::read_feature_cache_header(path);
    fuzz::require(head.sample_image.size() == head.sample_ids.size(),
                  "header: sample_image and sample_ids differ");
  } catch (const features::FeatureCacheError&) {
  }
  try {
    const features::FeatureCache cache = features::read_feature_cache(path);
    for (std::size_t i = 0; i < cache.size(); ++i) {
      fuzz::require(cache.target_of(i).size() == cache.channels, "a target column has the wrong size");
      fuzz::require(cache.source_of(i).size() == cache.channels, "a source column has the wrong size");
      const auto scene = cache.scene_of(i);
      fuzz::require(scene.rows() == cache.channels && scene.cols() == cache.scene_size.pixels(),
                    "a scene map has the wrong shape");
      fuzz::require(cache.index_of(cache.sample_ids[i]).has_value(), "a sample id is not found");
    }
  } catch (const features::FeatureCacheError&) {
  }
  return 0;
}
