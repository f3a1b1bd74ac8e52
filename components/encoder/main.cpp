// aben-encoder: fetch queries -> backbone features and x_rel (see encoder.hpp,
// docs/components.md).
#include <CLI/CLI.hpp>
#include <iostream>

#include "aben/util/install_paths.hpp"
#include "aben/vision/backbone_options.hpp"
#include "component/options.hpp"
#include "encoder/encoder.hpp"

int main(int argc, char** argv) {
  using namespace aben::encoder;
  EncoderConfig cfg;
  CLI::App app{"aben-encoder: FetchQuery -> EncodedFeatures (backbone crops + scene map, raw x_rel)"};
  aben::component::add_common_options(app, cfg.common);
  cfg.backbone.path = aben::util::shipped_file("models/backbone.ckpt");
  aben::vision::add_backbone_options(app, cfg.backbone);
  app.add_option("--max-side", cfg.limits.max_side, "Reject images with a side above N pixels")
      ->capture_default_str();
  aben::component::add_work_share_options(app, cfg.worker.share, "encoder");
  CLI11_PARSE(app, argc, argv);
  return aben::component::run_main("aben-encoder", [&] {
    aben::component::apply_common_options(cfg.common, "encoder");
    const auto s = run_encoder(cfg);
    std::cerr << "aben-encoder: " << aben::component::describe(s) << std::endl;
  });
}
