#pragma once
// The trainer's FeatureTable from common/vision's feature cache.
#include "aben/data/dataset.hpp"
#include "aben/features/feature_cache.hpp"
#include "aben/train/batching.hpp"

namespace aben::train {

// Moves the cache's matrices into a table; throws std::runtime_error when the cache does not
// describe `ds` (sample count or ids differ).
FeatureTable feature_table_from_cache(features::FeatureCache&& cache, const data::Dataset& ds,
                                      const std::string& source = "feature cache");

}  // namespace aben::train
