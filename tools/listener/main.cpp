// aben-listener-train: trains the listener that reranks a decoder's beam (--rerank listener of
// aben-train --evaluate and aben-decoder) on the decoder's own candidates over simulated data
// sets it was not trained on, labelled by the referential check. main() only declares the
// options; run_listener_train_command() (common/train/app.hpp) does the work.
#include <CLI/CLI.hpp>
#include <iostream>

#include "aben/train/app.hpp"
#include "aben/util/cli_checks.hpp"
#include "aben/util/install_paths.hpp"
#include "aben/util/log.hpp"
#include "aben/vision/backbone_options.hpp"

int main(int argc, char** argv) {
  aben::train::ListenerTrainCommand c;
  bool no_progress = false;
  CLI::App app{"Train a listener on a decoder's beam candidates, labelled by the referential check."};
  app.add_option("--decoder", c.decoder, "the decoder's model file (e.g. runs/x/best.ckpt)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--train-data", c.train_data,
                 "simulated data sets to train on (other seeds than the decoder's)")
      ->required()
      ->check(CLI::ExistingDirectory);
  app.add_option("--val-data", c.val_data,
                 "simulated data set that chooses the epoch and the log-prob weight")
      ->required()
      ->check(CLI::ExistingDirectory);
  app.add_option("--out", c.out, "the listener file; its report goes to <out>.json")->required();
  c.backbone.path = aben::util::shipped_file("models/backbone.ckpt");
  aben::vision::add_backbone_options(app, c.backbone);
  app.add_option("--beam", c.beam_width, "candidates per target (the beam width)")
      ->check(aben::util::finite_in(2, 64))
      ->capture_default_str();
  app.add_option("--sampled-candidates", c.sampled_candidates,
                 "candidates drawn from the decoder beside the beam's")
      ->check(aben::util::finite_in(0, 256))
      ->capture_default_str();
  app.add_option("--sample-temperature", c.sample_temperature, "the temperature of --sampled-candidates")
      ->check(aben::util::finite_in(0.05, 10))
      ->capture_default_str();
  app.add_option("--epochs", c.options.epochs, "epochs")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--lr", c.options.lr, "Adam learning rate")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--hidden", c.config.hidden, "first hidden layer")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--hash-dim", c.config.hash_dim, "hashed word and bigram features")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--seed", c.options.seed, "initialisation and shuffling")->capture_default_str();
  app.add_flag("--no-progress", no_progress, "no progress bars");
  CLI11_PARSE(app, argc, argv);
  try {
    aben::log::set_tag("aben-listener-train");
    c.options.progress = !no_progress;
    const auto report = aben::train::run_listener_train_command(c);
    std::cout << report.to_json().dump(2) << "\n";
    return 0;
  } catch (const std::exception& e) {
    aben::log::error(e.what());
    return 1;
  }
}
