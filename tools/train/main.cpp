// aben-train: trains ABEN on a data set (the cpu preset by default; --preset paper for Section
// V-B's settings), or, with --evaluate, decodes a split with a trained model and scores it.
#include <CLI/CLI.hpp>
#include <iostream>

#include "aben/train/app.hpp"
#include "aben/util/install_paths.hpp"
#include "aben/util/log.hpp"
#include "aben/vision/backbone_options.hpp"

int main(int argc, char** argv) {
  namespace tr = aben::train;
  tr::TrainCommand train;
  tr::EvaluateCommand eval;
  std::string schedule = "tf", split = "test", log_level = "info", evaluate_model;
  bool no_progress = false;

  CLI::App app{
      "Train the Attention Branch Encoder-Decoder Network (ABEN), or evaluate a trained model "
      "(--evaluate MODEL --split test)."};
  app.add_option(
         "--data", train.data_dir,
         "data set folder (annotations.json + images/), e.g. from aben-sim; required except with --plot")
      ->check(CLI::ExistingDirectory);
  app.add_option("--out", train.train.out_dir,
                 "output folder: best.ckpt, last.ckpt, train_log.csv, loss.png");
  train.features.backbone.path = aben::util::shipped_file("models/backbone.ckpt");
  aben::vision::add_backbone_options(app, train.features.backbone);
  app.add_option("--features", train.features.cache,
                 "feature cache file (default: <data>/features_<backbone id>.bin)");
  app.add_option("--preset", train.train.preset, "model size: paper | cpu | tiny")
      ->check(CLI::IsMember({"paper", "cpu", "tiny"}))
      ->capture_default_str();
  app.add_option("--epochs", train.train.epochs, "epochs (default: the preset's, paper 100)");
  app.add_option("--batch-size", train.train.batch_size, "pairs per optimiser step")->capture_default_str();
  app.add_option("--lr", train.train.lr, "Adam learning rate (default: the preset's, paper 1e-4)");
  app.add_option("--beta1", train.train.beta1, "Adam beta1")->capture_default_str();
  app.add_option("--beta2", train.train.beta2, "Adam beta2")->capture_default_str();
  app.add_option("--clip", train.train.clip_norm, "global gradient-norm clipping, <= 0 turns it off")
      ->capture_default_str();
  app.add_option("--lr-schedule", train.train.lr_schedule,
                 "constant (paper) | cosine (per epoch down to lr/50; the cpu preset's default)")
      ->check(CLI::IsMember({"constant", "cosine"}));
  app.add_option("--schedule", schedule, "tf (teacher forcing) | ss (scheduled sampling, linear decay)")
      ->check(CLI::IsMember({"tf", "ss"}))
      ->capture_default_str();
  app.add_option("--embedding", train.train.embedding, "subword | bert | word-skipgram")
      ->check(CLI::IsMember({"subword", "bert", "word-skipgram"}))
      ->capture_default_str();
  app.add_option("--bert-vocab", train.train.bert_vocab, "--embedding bert: BERT vocab.txt")
      ->check(CLI::ExistingFile);
  app.add_option("--bert-embeddings", train.train.bert_embeddings,
                 "--embedding bert: (V, E') .npy or word2vec text of the vocabulary's tokens")
      ->check(CLI::ExistingFile);
  app.add_flag("--freeze-embedding", train.train.freeze_embedding, "keep a given embedding matrix fixed");
  app.add_option("--vocab-size", train.train.vocab_size, "size of the learned WordPiece vocabulary")
      ->capture_default_str();
  app.add_option("--seed", train.train.seed, "seed of initialisation, data order and sampling")
      ->capture_default_str();
  app.add_option("--resume", train.train.resume, "continue the run of this last.ckpt")
      ->check(CLI::ExistingFile);
  app.add_option("--max-val-samples", train.train.max_val_samples,
                 "decode at most this many validation samples per epoch (0: all)")
      ->capture_default_str();
  app.add_option("--hidden", train.train.hidden, "override the preset's H (LSTM, x_e, v_k)");
  app.add_option("--embed", train.train.embed, "override the preset's E (embedding width)");
  app.add_option("--gen-hidden", train.train.gen_hidden, "override the preset's G (generation FC width)");
  app.add_option("--vab-channels", train.train.vab_channels, "override the preset's C (VAB channels)");
  app.add_option("--lstm-layers", train.train.lstm_layers, "override the preset's LSTM depth");
  app.add_option("--context", train.train.context, "override the preset's N (LAB context)");
  app.add_option("--dropout", train.train.dropout, "override the preset's dropout");
  app.add_option("--feature-dropout", train.train.feature_dropout,
                 "override the preset's dropout on the target and source features");
  app.add_option("--standardise-features", train.train.standardise_features,
                 "override the preset's standardisation of the target and source features (0 off, 1 on)")
      ->check(CLI::Range(0, 1));
  app.add_option("--vab-pool", train.train.vab_avg_pool,
                 "override the preset's 2x2 pooling of v_f (0 off, 1 on)")
      ->check(CLI::Range(0, 1));
  app.add_option("--select", train.train.select,
                 "best.ckpt by validation meteor (the paper) or referential (check share, ties by METEOR); "
                 "default: the preset's (cpu referential)")
      ->check(CLI::IsMember({"meteor", "referential"}));
  app.add_option("--val-beam", train.train.val_beam_width, "beam width of the per-epoch validation decode")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--self-critical-epochs", train.train.self_critical_epochs,
                 "the last N epochs add self-critical training rewarded by the referential check on the "
                 "training scene graphs (default: the preset's; cpu 10 of 40, paper 0)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--self-critical-samples", train.train.self_critical_samples,
                 "self-critical training: sentences drawn per target (>= 2; default 4)");
  app.add_option("--self-critical-weight", train.train.self_critical_weight,
                 "self-critical training: weight of the policy gradient against the cross-entropy (default: "
                 "the preset's; cpu 20, else 1)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--self-critical-reward", train.train.self_critical_reward,
                 "self-critical training: check (1 when the check passes) | listener (1 / number of objects "
                 "the sentence fits, when the target is one of them); default check")
      ->check(CLI::IsMember({"check", "listener"}));
  std::string plot_csv, plot_png;
  app.add_option("--plot", plot_csv,
                 "redraw the loss plot of this train_log.csv instead of training (--select: "
                 "the rule whose epoch to mark)")
      ->check(CLI::ExistingFile);
  app.add_option("--plot-out", plot_png, "--plot: the PNG to write (default: loss.png beside the CSV)");
  app.add_option("--evaluate", evaluate_model, "evaluate this model file instead of training")
      ->check(CLI::ExistingFile);
  app.add_option("--split", split, "--evaluate: train | val | test")->capture_default_str();
  app.add_option("--beam", eval.decode.beam_width, "--evaluate: beam width (1 = greedy)")
      ->capture_default_str();
  app.add_option("--length-alpha", eval.decode.length_alpha, "--evaluate: beam length normalisation")
      ->capture_default_str();
  app.add_option("--predictions", eval.predictions, "--evaluate: predictions JSONL path");
  app.add_option("--scores", eval.scores, "--evaluate: scores JSON path");
  app.add_flag("--no-progress", no_progress, "no progress bars");
  app.add_option("--log-level", log_level, "debug | info | warn | error")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  try {
    aben::log::set_level(aben::log::parse_level(log_level));
    aben::log::set_tag("aben-train");
    if (!plot_csv.empty()) {
      const std::filesystem::path csv = plot_csv;
      tr::run_plot_command(
          csv, plot_png.empty() ? csv.parent_path() / "loss.png" : std::filesystem::path(plot_png),
          train.train.select.empty() ? "meteor" : train.train.select);
      return 0;
    }
    if (train.data_dir.empty()) throw std::invalid_argument("--data is required (see --help)");
    if (!evaluate_model.empty()) {
      eval.model = evaluate_model;
      eval.data_dir = train.data_dir;
      eval.features = train.features;
      eval.split = aben::data::parse_split(split);
      eval.progress = !no_progress;
      const auto r = tr::run_evaluate_command(eval);
      std::cout << r.report.to_json().dump(2) << "\n";
      aben::log::info("predictions: ", r.predictions.string(), ", scores: ", r.scores.string());
      return 0;
    }
    if (train.train.out_dir.empty()) throw std::invalid_argument("--out is required for training");
    train.train.schedule = tr::parse_schedule(schedule);
    train.train.progress = !no_progress;
    tr::run_train_command(train);
    return 0;
  } catch (const tr::TrainingError& e) {
    aben::log::error(e.what());
    return 3;
  } catch (const std::exception& e) {
    aben::log::error(e.what());
    return 2;
  }
}
