// aben-features: computes (or reuses) the feature cache of a data set for a backbone.
#include <CLI/CLI.hpp>
#include <iostream>

#include "aben/data/dataset.hpp"
#include "aben/features/feature_cache.hpp"
#include "aben/util/install_paths.hpp"
#include "aben/util/log.hpp"
#include "aben/vision/backbone_options.hpp"
#include "aben/vision/dnn_backbone.hpp"
#include "aben/vision/open_backbone.hpp"

int main(int argc, char** argv) {
  using namespace aben;
  CLI::App app{"aben-features: backbone features of a data set, cached in one file"};
  std::string data_dir, out, level = "info";
  vision::BackboneSpec spec;
  features::FeatureCacheOptions opt;
  bool list_layers = false;
  app.add_option("--data", data_dir, "data set folder");
  spec.path = aben::util::shipped_file("models/backbone.ckpt");
  vision::BackboneOptionNames names;
  names.alias_prefixes = {"dnn"};  // the options' first spelling
  vision::add_backbone_options(app, spec, names);
  app.add_flag("--list-layers", list_layers, "print the layer names of an OpenCV DNN model and exit");
  app.add_option("--out", out, "feature cache file");
  app.add_flag("--rebuild", opt.rebuild, "recompute even if the cache is valid (or corrupt)");
  app.add_option("--batch", opt.batch, "crops per backbone call")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--log-level", level, "debug, info, warn, error")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    log::set_level(log::parse_level(level));
    if (list_layers) {
      vision::DnnBackboneConfig c;
      c.model = spec.path;
      c.config = spec.config;
      c.scene_size = c.crop_size = spec.size;
      for (const auto& n : vision::DnnBackbone(c).layer_names()) std::cout << n << "\n";
      return 0;
    }
    if (data_dir.empty() || out.empty()) throw std::invalid_argument("--data and --out are required");
    auto backbone = vision::open_backbone(spec);
    const data::Dataset ds = data::load_dataset(data_dir);
    const auto cache = features::load_or_build(ds, *backbone, out, opt);
    std::cout << "{\"out\": \"" << out << "\", \"backbone\": \"" << cache.backbone_id
              << "\", \"samples\": " << cache.size() << ", \"images\": " << cache.image_ids.size()
              << ", \"channels\": " << cache.channels << ", \"scene_map\": [" << cache.scene_size.h << ", "
              << cache.scene_size.w << "]}\n";
  } catch (const std::exception& e) {
    std::cerr << "aben-features: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
