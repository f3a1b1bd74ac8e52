#pragma once
// Builds the default simulated data set: scenes from sim::generate_scene, references from
// sim::write_references, split by image, written as PNG files plus annotations.json.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include "aben/data/dataset.hpp"

namespace aben::data {

struct SimulationConfig {
  std::uint64_t seed = 20200308;
  int images = 308;  // paper: 308 images
  int targets = -1;  // -1: images * 1099 / 308 (paper: 1,099 targets)
  int pairs = -1;    // -1: images * 2865 / 308 (paper: 2,865 pairs)
  double misspelling_rate = 0.05;
  int threads = 2;
};

// Per split: images, targets and pairs the plan asked for and got.
struct SimulationSummary {
  int images[3] = {0, 0, 0};
  int targets[3] = {0, 0, 0};
  int pairs[3] = {0, 0, 0};
  double objects_per_scene = 0;
  double needs_relation_share = 0;  // targets that need a relation to be unique
  double type_ambiguous_share = 0;  // targets whose kind alone names several objects
  double seconds = 0;
  std::string to_string() const;
};

// Writes `out_dir`/images/*.png and `out_dir`/annotations.json. `progress(done, total)` is
// called after each image (from the calling thread). Throws on I/O errors.
SimulationSummary simulate_dataset(const SimulationConfig& config, const std::filesystem::path& out_dir,
                                   const std::function<void(int, int)>& progress = {});

// Writes annotated example images (target green, source blue, references below) to
// `out_dir`/preview_<i>.png, downscaled by `scale`. Returns the paths written.
std::vector<std::filesystem::path> write_previews(const Dataset& ds, const std::filesystem::path& out_dir,
                                                  int count, double scale = 0.5);

}  // namespace aben::data
