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
  double dead_after = 3.0, stale_after = 60.0;
  CLI::App app{"aben-encoder: FetchQuery -> EncodedFeatures (backbone crops + scene map, raw x_rel)"};
  aben::component::add_common_options(app, cfg.common);
  cfg.backbone.path = aben::util::shipped_file("models/backbone.ckpt");
  aben::vision::add_backbone_options(app, cfg.backbone);
  app.add_option("--max-side", cfg.limits.max_side, "Reject images with a side above N pixels")
      ->capture_default_str();
  app.add_option("--dead-after", dead_after, "Seconds without heartbeat before a peer encoder counts as dead")
      ->capture_default_str();
  app.add_option("--stale-after", stale_after,
                 "Seconds before a request parked for a peer is claimed (0: never)")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    aben::component::apply_common_options(cfg.common, "encoder");
    cfg.worker.share.dead_after = std::chrono::milliseconds(static_cast<long>(dead_after * 1000));
    cfg.worker.share.stale_after = std::chrono::milliseconds(static_cast<long>(stale_after * 1000));
    const auto s = run_encoder(cfg);
    std::cerr << "aben-encoder: processed=" << s.processed << " rejected=" << s.rejected
              << " claimed=" << s.claimed << std::endl;
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "aben-encoder: error: " << e.what() << std::endl;
    return 1;
  }
}
