// aben-train: trains ABEN on a data set (the cpu preset by default; --preset paper for Section
// V-B's settings), or, with --evaluate, decodes a split with a trained model and scores it, or,
// with --plot, redraws a run's loss plot. main() only declares the options; run_train_tool()
// (common/train/app.hpp) does the work.
#include <CLI/CLI.hpp>
#include <iostream>

#include "aben/train/app.hpp"
#include "aben/util/cli_checks.hpp"
#include "aben/util/install_paths.hpp"
#include "aben/util/log.hpp"
#include "aben/vision/backbone_options.hpp"

namespace {

namespace tr = aben::train;

void add_data_options(CLI::App& app, tr::TrainToolCommand& c) {
  app.add_option(
         "--data", c.train.data_dir,
         "data set folder (annotations.json + images/), e.g. from aben-sim; required except with --plot")
      ->check(CLI::ExistingDirectory);
  app.add_option("--out", c.train.train.out_dir,
                 "output folder: best.ckpt, last.ckpt, train_log.csv, loss.png");
  c.train.features.backbone.path = aben::util::shipped_file("models/backbone.ckpt");
  aben::vision::add_backbone_options(app, c.train.features.backbone);
  app.add_option("--features", c.train.features.cache,
                 "feature cache file (default: <data>/features_<backbone id>.bin)");
}

void add_optimiser_options(CLI::App& app, tr::TrainToolCommand& c) {
  tr::TrainOptions& t = c.train.train;
  app.add_option("--preset", t.preset,
                 "model size and recipe: paper | cpu | table (the cpu size, the paper's recipe) | tiny")
      ->check(CLI::IsMember({"paper", "cpu", "table", "tiny"}))
      ->capture_default_str();
  app.add_option("--model", t.model,
                 "aben | multi-abn (Magassouba et al. 2019) | vse (Vinyals et al. 2015): the paper "
                 "table's baselines")
      ->check(CLI::IsMember({"aben", "multi-abn", "vse"}))
      ->capture_default_str();
  app.add_option("--epochs", t.epochs, "epochs (default: the preset's, paper 100)");
  app.add_option("--batch-size", t.batch_size, "pairs per optimiser step")->capture_default_str();
  app.add_option("--lr", t.lr, "Adam learning rate (default: the preset's, paper 1e-4)");
  app.add_option("--beta1", t.beta1, "Adam beta1")->capture_default_str();
  app.add_option("--beta2", t.beta2, "Adam beta2")->capture_default_str();
  app.add_option("--clip", t.clip_norm, "global gradient-norm clipping, <= 0 turns it off")
      ->capture_default_str();
  app.add_option("--lr-schedule", t.lr_schedule,
                 "constant (paper) | cosine (per epoch down to lr/50; the cpu preset's default)")
      ->check(CLI::IsMember({"constant", "cosine"}));
  app.add_option("--schedule", c.schedule, "tf (teacher forcing) | ss (scheduled sampling, linear decay)")
      ->check(CLI::IsMember({"tf", "ss"}))
      ->capture_default_str();
}

void add_embedding_options(CLI::App& app, tr::TrainOptions& t) {
  app.add_option("--embedding", t.embedding, "subword | bert | word-skipgram")
      ->check(CLI::IsMember({"subword", "bert", "word-skipgram"}))
      ->capture_default_str();
  app.add_option("--bert-vocab", t.bert_vocab, "--embedding bert: BERT vocab.txt")->check(CLI::ExistingFile);
  app.add_option("--bert-embeddings", t.bert_embeddings,
                 "--embedding bert: (V, E') .npy or word2vec text of the vocabulary's tokens")
      ->check(CLI::ExistingFile);
  app.add_flag("--freeze-embedding", t.freeze_embedding, "keep a given embedding matrix fixed");
  app.add_option("--vocab-size", t.vocab_size, "size of the learned WordPiece vocabulary")
      ->capture_default_str();
}

void add_run_options(CLI::App& app, tr::TrainOptions& t) {
  app.add_option("--seed", t.seed, "seed of initialisation, data order and sampling")->capture_default_str();
  app.add_option("--resume", t.resume, "continue the run of this last.ckpt")->check(CLI::ExistingFile);
  app.add_option("--max-val-samples", t.max_val_samples,
                 "decode at most this many validation samples per epoch (0: all)")
      ->capture_default_str();
}

void add_model_options(CLI::App& app, tr::TrainOptions& t) {
  app.add_option("--hidden", t.hidden, "override the preset's H (LSTM, x_e, v_k)");
  app.add_option("--embed", t.embed, "override the preset's E (embedding width)");
  app.add_option("--gen-hidden", t.gen_hidden, "override the preset's G (generation FC width)");
  app.add_option("--vab-channels", t.vab_channels, "override the preset's C (VAB channels)");
  app.add_option("--lstm-layers", t.lstm_layers, "override the preset's LSTM depth");
  app.add_option("--context", t.context, "override the preset's N (LAB context)");
  app.add_option("--dropout", t.dropout, "override the preset's dropout");
  app.add_option("--feature-dropout", t.feature_dropout,
                 "override the preset's dropout on the target and source features");
  app.add_option("--standardise-features", t.standardise_features,
                 "override the preset's standardisation of the target and source features (0 off, 1 on)")
      ->check(CLI::Range(0, 1));
  app.add_option("--vab-pool", t.vab_avg_pool, "override the preset's 2x2 pooling of v_f (0 off, 1 on)")
      ->check(CLI::Range(0, 1));
  app.add_option("--neighbourhood", t.neighbourhood,
                 "x_f also gets the scene map's cells under and around the target (0 off, 1 on; default off)")
      ->check(CLI::Range(0, 1));
}

void add_validation_options(CLI::App& app, tr::TrainOptions& t) {
  app.add_option("--select", t.select,
                 "best.ckpt by validation meteor (the paper) or referential (check share, ties by METEOR); "
                 "default: the preset's (cpu referential)")
      ->check(CLI::IsMember({"meteor", "referential"}));
  app.add_option(
         "--select-min-meteor", t.select_min_meteor,
         "--select: epochs below this validation METEOR are chosen only when no epoch clears the floors "
         "(default 0)")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--select-min-bleu4", t.select_min_bleu4,
                 "--select: the same floor for validation BLEU-4 (default 0)")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--val-beam", t.val_beam_width, "beam width of the per-epoch validation decode")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
}

void add_self_critical_options(CLI::App& app, tr::TrainOptions& t) {
  app.add_option("--self-critical-epochs", t.self_critical_epochs,
                 "the last N epochs add self-critical training rewarded by the referential check on the "
                 "training scene graphs (default: the preset's; cpu 10 of 40, paper 0)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--self-critical-samples", t.self_critical_samples,
                 "self-critical training: sentences drawn per target (>= 2; default 4)");
  app.add_option("--self-critical-weight", t.self_critical_weight,
                 "self-critical training: weight of the policy gradient against the cross-entropy (default: "
                 "the preset's; cpu 20, else 1)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--self-critical-reward", t.self_critical_reward,
                 "self-critical training: check (1 when the check passes) | listener (1 / number of objects "
                 "the sentence fits, when the target is one of them); default check")
      ->check(CLI::IsMember({"check", "listener"}));
  app.add_option(
         "--self-critical-cider", t.self_critical_cider,
         "self-critical training: a draw that earns a reward gets it times 1 + this times its CIDEr-D "
         "against its target's references (training split's document frequencies), to keep the "
         "references' wording (default 0: the check alone)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--self-critical-style", t.self_critical_style,
                 "self-critical training: how --self-critical-cider enters: scale (the reward of a passing "
                 "draw) | bonus (added to a passing draw's advantage when its CIDEr-D is above its target's "
                 "passing draws' mean; never negative); default scale")
      ->check(CLI::IsMember({"scale", "bonus"}));
}

void add_plot_and_evaluate_options(CLI::App& app, tr::TrainToolCommand& c) {
  app.add_option("--plot", c.plot_csv,
                 "redraw the loss plot of this train_log.csv instead of training (--select: "
                 "the rule whose epoch to mark)")
      ->check(CLI::ExistingFile);
  app.add_option("--plot-out", c.plot_png, "--plot: the PNG to write (default: loss.png beside the CSV)");
  app.add_option("--evaluate", c.evaluate.model, "evaluate this model file instead of training")
      ->check(CLI::ExistingFile);
  app.add_option("--split", c.split,
                 "--evaluate: train | val | test | all (every sample: a data set the model never saw)")
      ->check(CLI::IsMember({"train", "val", "test", "all"}))
      ->capture_default_str();
  app.add_option("--beam", c.evaluate.decode.beam_width, "--evaluate: beam width (1 = greedy)")
      ->check(aben::util::finite_in(1, 64))
      ->capture_default_str();
  app.add_option(
         "--rerank", c.evaluate.rerank,
         "--evaluate: which of the beam's candidates to keep: none (the most likely) | listener (the "
         "one --listener finds least ambiguous) | check (the first that passes the referential check: "
         "an oracle, the ceiling of any reranker)")
      ->check(CLI::IsMember({"none", "listener", "check"}))
      ->capture_default_str();
  app.add_option("--listener", c.evaluate.listener, "--evaluate: listener file for --rerank listener")
      ->check(CLI::ExistingFile);
  app.add_option("--sampled-candidates", c.evaluate.sampled_candidates,
                 "--evaluate with --rerank: this many candidates drawn from the model beside the beam's")
      ->check(aben::util::finite_in(0, 256))
      ->capture_default_str();
  app.add_option("--sample-temperature", c.evaluate.sample_temperature,
                 "--evaluate: the temperature of --sampled-candidates")
      ->check(aben::util::finite_in(0.05, 10))
      ->capture_default_str();
  app.add_option("--length-alpha", c.evaluate.decode.length_alpha, "--evaluate: beam length normalisation")
      ->check(aben::util::finite_in(0, 10))
      ->capture_default_str();
  app.add_option("--precision", c.evaluate.precision,
                 "--evaluate: the weights decoding streams, fp32 | bf16 (the decoder's --precision)")
      ->check(CLI::IsMember({"fp32", "bf16"}))
      ->capture_default_str();
  app.add_option("--decode-batch", c.evaluate.batch_size,
                 "--evaluate: samples per model call (the decoder's --batch; sentences may differ, "
                 "docs/performance.md)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option(
      "--predictions", c.evaluate.predictions,
      "--evaluate: write the predictions (JSONL) here; nothing is written without it, the folder must exist");
  app.add_option(
      "--scores", c.evaluate.scores,
      "--evaluate: write the scores (JSON) here; nothing is written without it, the folder must exist");
}

}  // namespace

int main(int argc, char** argv) {
  tr::TrainToolCommand command;
  bool no_progress = false;
  std::string log_level = "info";
  CLI::App app{
      "Train the Attention Branch Encoder-Decoder Network (ABEN), or evaluate a trained model "
      "(--evaluate MODEL --split test)."};
  add_data_options(app, command);
  add_optimiser_options(app, command);
  add_embedding_options(app, command.train.train);
  add_run_options(app, command.train.train);
  add_model_options(app, command.train.train);
  add_validation_options(app, command.train.train);
  add_self_critical_options(app, command.train.train);
  add_plot_and_evaluate_options(app, command);
  app.add_flag("--no-progress", no_progress, "no progress bars");
  app.add_option("--log-level", log_level, "debug | info | warn | error")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  try {
    aben::log::set_level(aben::log::parse_level(log_level));
    aben::log::set_tag("aben-train");
    command.progress = !no_progress;
    tr::run_train_tool(std::move(command), std::cout);
    return 0;
  } catch (const tr::TrainingError& e) {
    aben::log::error(e.what());
    return 3;
  } catch (const std::exception& e) {
    aben::log::error(e.what());
    return 2;
  }
}
