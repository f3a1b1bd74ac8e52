#pragma once
// The trainer's FeatureTable from common/vision's feature cache.
#include "data/dataset.hpp"
#include "train/batching.hpp"
#include "vision/feature_cache.hpp"

namespace aben::train {

// Moves the cache's matrices into a table; throws std::runtime_error when the cache does not
// describe `ds` (sample count or ids differ).
FeatureTable feature_table_from_cache(vision::FeatureCache&& cache, const data::Dataset& ds,
                                      const std::string& source = "feature cache");

}  // namespace aben::train
