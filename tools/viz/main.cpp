// aben-viz: attention pictures of decoded samples: the scene with target and source, the VAB map
// at chosen steps over the scene, the generated and reference sentences, and the LAB weights over
// the preceding subwords (the paper's Fig. 6).
#include <CLI/CLI.hpp>
#include <iostream>

#include "aben/train/app.hpp"
#include "aben/util/cli_checks.hpp"
#include "aben/util/install_paths.hpp"
#include "aben/util/log.hpp"
#include "aben/vision/backbone_options.hpp"

int main(int argc, char** argv) {
  namespace tr = aben::train;
  tr::VizCommand c;
  std::string split = "test";
  std::vector<int> visual_steps, linguistic_steps;
  CLI::App app{"Draw ABEN's visual and linguistic attention for decoded samples as PNG."};
  c.model = aben::util::shipped_file("models/aben-cpu.ckpt");
  app.add_option("--model", c.model, "model file (default: the shipped model)")
      ->check(CLI::ExistingFile)
      ->capture_default_str();
  app.add_option("--data", c.data_dir, "data set folder")->required()->check(CLI::ExistingDirectory);
  app.add_option("--out", c.out, "PNG file (one sample) or folder (<sample id>.png)")->required();
  c.features.backbone.path = aben::util::shipped_file("models/backbone.ckpt");
  aben::vision::BackboneOptionNames names;
  names.backbone_help = "the backbone the model was trained with (default: the shipped one)";
  aben::vision::add_backbone_options(app, c.features.backbone, names);
  app.add_option("--features", c.features.cache,
                 "feature cache file (default: <data>/features_<backbone id>.bin)");
  app.add_option("--sample", c.sample_ids, "sample id(s), e.g. img0012_t1 (default: the first of --split)");
  app.add_option("--split", split, "train | val | test")->capture_default_str();
  app.add_option("--count", c.count, "without --sample: how many samples of the split")
      ->capture_default_str();
  app.add_option("--beam", c.decode.beam_width, "beam width (1 = greedy)")
      ->check(aben::util::finite_in(1, 64))
      ->capture_default_str();
  app.add_option(
         "--listener", c.listener,
         "rerank the beam with this listener (aben-listener-train), as aben-decoder --rerank listener")
      ->check(CLI::ExistingFile);
  app.add_option("--visual-steps", visual_steps, "1-based steps for the four VAB panels");
  app.add_option("--linguistic-steps", linguistic_steps, "1-based steps for the LAB rows");
  app.add_option("--alpha", c.figure.alpha, "opacity of the attention colours")->capture_default_str();
  app.add_option("--posterize", c.posterize_bits, "keep this many bits per channel (4: ~5x smaller PNG)")
      ->check(CLI::Range(1, 8))
      ->capture_default_str();
  app.add_option("--width", c.figure.width, "picture width")->capture_default_str();
  app.add_option("--height", c.figure.height, "picture height")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    aben::log::set_tag("aben-viz");
    c.split = aben::data::parse_split(split);
    for (int s : visual_steps) c.figure.visual_steps.push_back(s - 1);
    for (int s : linguistic_steps) c.figure.linguistic_steps.push_back(s - 1);
    for (const auto& p : tr::run_viz_command(c)) std::cout << p.string() << "\n";
    return 0;
  } catch (const std::exception& e) {
    aben::log::error("aben-viz: ", e.what());
    return 2;
  }
}
