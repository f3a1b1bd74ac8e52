// aben-decoder: encoded features -> fetching instructions with attention (see decoder.hpp,
// docs/components.md).
#include <CLI/CLI.hpp>
#include <iostream>

#include "aben/util/cli_checks.hpp"
#include "aben/util/install_paths.hpp"
#include "component/options.hpp"
#include "decoder/decoder.hpp"

int main(int argc, char** argv) {
  using namespace aben::decoder;
  DecoderConfig cfg;
  bool any_backbone = false;
  CLI::App app{"aben-decoder: EncodedFeatures -> Instruction (ABEN, greedy or beam search)"};
  aben::component::add_common_options(app, cfg.common);
  cfg.model = aben::util::shipped_file("models/aben-cpu.ckpt");
  app.add_option("--model", cfg.model, "Model file (aben-train's best.ckpt; default: the shipped model)")
      ->check(CLI::ExistingFile)
      ->capture_default_str();
  app.add_option("--beam", cfg.options.decode.beam_width, "Beam width (1: greedy)")
      ->check(aben::util::finite_in(1, 64))
      ->capture_default_str();
  app.add_option("--length-alpha", cfg.options.decode.length_alpha, "Beam length normalisation exponent")
      ->check(aben::util::finite_in(0, 10))
      ->capture_default_str();
  app.add_option("--max-length", cfg.options.decode.max_length, "Decoding limit in subwords (0: the model's)")
      ->check(aben::util::finite_in(0, 1000))
      ->capture_default_str();
  std::string precision = "fp32";
  app.add_option("--precision", precision,
                 "Weights decoding streams: fp32 | bf16 (halves the bytes per step; sentences may differ, "
                 "docs/results.md)")
      ->check(CLI::IsMember({"fp32", "bf16"}))
      ->capture_default_str();
  std::string rerank = "none";
  app.add_option(
         "--rerank", rerank,
         "Which beam candidate to publish: none (the most likely) | listener (the one --listener finds "
         "least ambiguous; use a beam of 8)")
      ->check(CLI::IsMember({"none", "listener"}))
      ->capture_default_str();
  app.add_option("--listener", cfg.listener, "Listener file (aben-listener-train) for --rerank listener")
      ->check(CLI::ExistingFile);
  aben::component::add_batch_options(app, cfg.worker);  // --batch, --batch-wait
  app.add_flag("--any-backbone", any_backbone, "Accept features of another backbone than the model's");
  aben::component::add_work_share_options(app, cfg.worker.share, "decoder");
  CLI11_PARSE(app, argc, argv);
  return aben::component::run_main("aben-decoder", [&] {
    aben::component::apply_common_options(cfg.common, "decoder");
    cfg.options.check_backbone = !any_backbone;
    cfg.options.precision = aben::model::parse_decode_precision(precision);
    if ((rerank == "listener") != !cfg.listener.empty())
      throw std::invalid_argument("--rerank listener and --listener FILE go together");
    const auto s = run_decoder(cfg);
    std::cerr << "aben-decoder: " << aben::component::describe(s) << std::endl;
  });
}
