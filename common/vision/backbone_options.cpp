#include "aben/vision/backbone_options.hpp"

#include <CLI/CLI.hpp>

namespace aben::vision {

namespace {
// "--backbone-layer" plus its aliases: "--backbone-layer,--dnn-layer".
std::string names_of(const std::string& suffix, const BackboneOptionNames& names) {
  std::string all = "--backbone-";
  all += suffix;
  for (const auto& prefix : names.alias_prefixes) {
    all += ",--";
    all += prefix;
    all += '-';
    all += suffix;
  }
  return all;
}
}  // namespace

void add_backbone_options(CLI::App& app, BackboneSpec& spec, const BackboneOptionNames& names) {
  app.add_option("--backbone", spec.path, names.backbone_help)->capture_default_str();
  app.add_option(names_of("config", names), spec.config,
                 "OpenCV DNN: network configuration (.prototxt, .cfg, .pbtxt)")
      ->check(CLI::ExistingFile);
  app.add_option(names_of("layer", names), spec.layer,
                 "OpenCV DNN: the layer read for the crops and the scene map (default: the network's output; "
                 "aben-features --list-layers prints the names)");
  app.add_option(names_of("size", names), spec.size, "OpenCV DNN: square input size")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_flag(names_of("bgr", names), spec.bgr, "OpenCV DNN: the model expects BGR input");
}

}  // namespace aben::vision
