// aben-sim: writes the simulated data set (PNG images + annotations.json), or renders
// annotated preview images of an existing data set.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>

#include "aben/data/dataset.hpp"
#include "aben/data/simulated_dataset.hpp"
#include "aben/util/progress.hpp"

int main(int argc, char** argv) {
  CLI::App app{"aben-sim: the simulated home-scene data set of aben"};
  aben::data::SimulationConfig cfg;
  std::string out_dir, preview_dir, data_dir;
  int samples = 3;
  double scale = 0.5;
  app.add_option("--out", out_dir, "write the data set to this folder");
  app.add_option("--seed", cfg.seed, "data-set seed")->capture_default_str();
  app.add_option("--images", cfg.images, "number of images (paper: 308)")->capture_default_str();
  app.add_option("--targets", cfg.targets, "number of targets (default: images * 1099 / 308)");
  app.add_option("--pairs", cfg.pairs, "image-sentence pairs (default: images * 2865 / 308)");
  app.add_option("--misspelling-rate", cfg.misspelling_rate, "share of sentences with one typo")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app.add_option("--threads", cfg.threads, "worker threads")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--preview", preview_dir, "write annotated example images to this folder");
  app.add_option("--data", data_dir, "data set to preview (default: --out)");
  app.add_option("--samples", samples, "number of preview images")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--scale", scale, "preview scale")->check(CLI::Range(0.1, 1.0))->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  if (out_dir.empty() && preview_dir.empty()) {
    std::cerr << "aben-sim: give --out DIR (write a data set) and/or --preview DIR (render examples)\n";
    return 2;
  }
  try {
    if (!out_dir.empty()) {
      aben::ProgressBar bar("simulating", cfg.images);
      const auto summary = aben::data::simulate_dataset(cfg, out_dir, [&](int, int) { bar.advance(); });
      bar.finish();
      std::cout << summary.to_string() << "\n";
    }
    if (!preview_dir.empty()) {
      const std::string dir = data_dir.empty() ? out_dir : data_dir;
      if (dir.empty()) throw std::invalid_argument("--preview needs --data DIR (or --out DIR)");
      const auto ds = aben::data::load_dataset(dir);
      for (const auto& p : aben::data::write_previews(ds, preview_dir, samples, scale))
        std::cout << p.string() << "\n";
    }
  } catch (const std::exception& e) {
    std::cerr << "aben-sim: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
