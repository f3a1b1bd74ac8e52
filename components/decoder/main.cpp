// aben-decoder: encoded features -> fetching instructions with attention (see decoder.hpp,
// docs/components.md).
#include <CLI/CLI.hpp>
#include <iostream>

#include "aben/util/install_paths.hpp"
#include "component/options.hpp"
#include "decoder/decoder.hpp"

int main(int argc, char** argv) {
  using namespace aben::decoder;
  DecoderConfig cfg;
  double dead_after = 3.0, stale_after = 60.0;
  bool any_backbone = false;
  CLI::App app{"aben-decoder: EncodedFeatures -> Instruction (ABEN, greedy or beam search)"};
  aben::component::add_common_options(app, cfg.common);
  cfg.model = aben::util::shipped_file("models/aben-cpu.ckpt");
  app.add_option("--model", cfg.model, "Model file (aben-train's best.ckpt; default: the shipped model)")
      ->check(CLI::ExistingFile)
      ->capture_default_str();
  app.add_option("--beam", cfg.options.decode.beam_width, "Beam width (1: greedy)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--length-alpha", cfg.options.decode.length_alpha, "Beam length normalisation exponent")
      ->capture_default_str();
  app.add_option("--max-length", cfg.options.decode.max_length, "Decoding limit in subwords (0: the model's)")
      ->capture_default_str();
  app.add_option("--batch", cfg.worker.batch, "Samples per model call")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_flag("--any-backbone", any_backbone, "Accept features of another backbone than the model's");
  app.add_option("--dead-after", dead_after, "Seconds without heartbeat before a peer decoder counts as dead")
      ->capture_default_str();
  app.add_option("--stale-after", stale_after,
                 "Seconds before a request parked for a peer is claimed (0: never)")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    aben::component::apply_common_options(cfg.common, "decoder");
    cfg.options.check_backbone = !any_backbone;
    cfg.worker.share.dead_after = std::chrono::milliseconds(static_cast<long>(dead_after * 1000));
    cfg.worker.share.stale_after = std::chrono::milliseconds(static_cast<long>(stale_after * 1000));
    const auto s = run_decoder(cfg);
    std::cerr << "aben-decoder: processed=" << s.processed << " rejected=" << s.rejected
              << " claimed=" << s.claimed << std::endl;
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "aben-decoder: error: " << e.what() << std::endl;
    return 1;
  }
}
