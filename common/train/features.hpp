#pragma once
// The trainer's FeatureTable from common/vision's feature cache.
#include "aben/data/dataset.hpp"
#include "aben/train/batching.hpp"
#include "aben/vision/feature_cache.hpp"

namespace aben::train {

// Moves the cache's matrices into a table; throws std::runtime_error when the cache does not
// describe `ds` (sample count or ids differ).
FeatureTable feature_table_from_cache(vision::FeatureCache&& cache, const data::Dataset& ds,
                                      const std::string& source = "feature cache");

}  // namespace aben::train
