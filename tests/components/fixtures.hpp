#pragma once
// Shared fixtures of the component unit tests: a tiny simulated data set made once per test
// binary in a temporary folder.
#include <unistd.h>

#include <filesystem>
#include <string>

#include "data/simulated_dataset.hpp"

namespace aben::testing {

inline std::filesystem::path temp_dir(const std::string& name) {
  auto p = std::filesystem::temp_directory_path() / ("aben-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::create_directories(p);
  return p;
}

// 6 images (about 20 samples, 2 in the test split), made on first use.
inline const std::filesystem::path& tiny_dataset() {
  static const std::filesystem::path dir = [] {
    auto d = temp_dir("components-data");
    data::SimulationConfig cfg;
    cfg.images = 6;
    cfg.threads = 1;
    data::simulate_dataset(cfg, d);
    return d;
  }();
  return dir;
}

}  // namespace aben::testing
