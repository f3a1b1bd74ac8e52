#pragma once
// Training of ABEN (paper Section V-B): Adam (lr 1e-4, beta1 0.7, beta2 0.99999), batch 32,
// 100 epochs, teacher forcing or scheduled sampling, the loss L_v + L_l + L_g.
//
// Every epoch: one pass over the training pairs in a shuffled order (in the last
// self_critical_epochs with a self-critical step per batch, self_critical.hpp), then the
// validation loss (teacher forced, inference mode) and the validation METEOR / BLEU-4 / CIDEr /
// referential share of beam decoding of the validation samples (common/metrics). Writes into the
// output folder:
//   last.ckpt   the model after the latest epoch, with Adam's state (for --resume)
//   best.ckpt   the model of the epoch `select` prefers (best_epoch(), history.hpp; no optimiser state)
//   train_log.csv, loss.png (the paper's Fig. 4), vocab.txt (the vocabulary used)
//
// Determinism: the order of the pairs and the random numbers of an epoch (scheduled-sampling
// coins, dropout) come from generators seeded by (seed, epoch) alone, so a run resumed from
// last.ckpt continues bit-exactly: the same parameters as an uninterrupted run.
//
// A non-finite loss, gradient norm or parameter stops the run with TrainingError; the
// checkpoints written before (the last good epoch) are left untouched.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "aben/data/dataset.hpp"
#include "aben/model/aben.hpp"
#include "aben/model/model_bundle.hpp"
#include "aben/nn/adam.hpp"
#include "aben/nn/params.hpp"
#include "aben/text/sentence_codec.hpp"
#include "aben/train/batching.hpp"
#include "aben/train/history.hpp"

namespace aben::train {

class ReferenceStyle;  // self_critical.hpp

class TrainingError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Schedule { kTeacherForcing, kScheduledSampling };
Schedule parse_schedule(const std::string& name);  // "tf" | "ss"; throws std::invalid_argument
const char* schedule_name(Schedule s);
// The probability of feeding the label in epoch `epoch` (0-based) of `max_epoch`:
// 1 for teacher forcing; the paper's linear decay (max_epoch - epoch) / max_epoch for SS.
double teacher_forcing_probability(Schedule s, int epoch, int max_epoch);

struct TrainOptions {
  std::filesystem::path out_dir;  // required
  std::string preset = "cpu";     // model::AbenConfig::preset
  std::string model = "aben";     // model::AbenConfig::architecture: aben | multi-abn | vse
  int epochs = 0;                 // 0: the preset's default (paper 100, see preset_epochs)
  int batch_size = 32;
  double lr = 0;                        // 0: the preset's default (paper 1e-4)
  double beta1 = 0.7, beta2 = 0.99999;  // the paper's Adam
  double clip_norm = 5.0;               // global gradient-norm clipping (<= 0: off)
  std::string lr_schedule;  // "constant" (paper) | "cosine" (per epoch, to lr/50); "": the preset's
  Schedule schedule = Schedule::kTeacherForcing;
  std::string embedding = "subword";      // "subword" | "bert" | "word-skipgram"
  std::filesystem::path bert_vocab;       // --embedding bert: vocab.txt
  std::filesystem::path bert_embeddings;  // --embedding bert: (V, E') .npy or word2vec text
  bool freeze_embedding = false;
  int vocab_size = 1000;     // learned WordPiece vocabulary size (subword)
  int skipgram_epochs = 20;  // word-skipgram: skip-gram training epochs
  std::uint64_t seed = 1;
  std::filesystem::path resume;                       // last.ckpt of an earlier run: continue it
  int eval_batch_size = 64;                           // validation loss and decoding
  int max_val_samples = 0;                            // 0: every validation sample is decoded for METEOR
  int val_beam_width = model::kDefaultToolBeamWidth;  // the per-epoch validation decode (1: greedy)
  // What best.ckpt is chosen by: "meteor" (the paper: validation METEOR) or "referential" (the
  // share of validation instructions passing the referential check, ties by METEOR);
  // "": the preset's (cpu "referential", paper and tiny "meteor").
  std::string select;
  // Validation floors of that choice (SelectionFloors, history.hpp). -1: the resumed run's, else 0.
  double select_min_meteor = -1, select_min_bleu4 = -1;
  bool progress = true;  // progress bars on stderr
  // Model overrides on top of the preset (0 / negative: keep the preset's value).
  nn::Index hidden = 0, embed = 0, gen_hidden = 0, vab_channels = 0, lstm_layers = 0, context = 0;
  double dropout = -1;
  double feature_dropout = -1;
  int standardise_features = -1;  // 0 / 1: off / on; -1: the preset's
  int vab_avg_pool = -1;          // 0 / 1: turn the VAB's 2x2 pooling of v_f off / on; -1: the preset's
  int neighbourhood = -1;  // 0 / 1: x_f without / with the target's neighbourhood (AbenConfig); -1: preset's
  // Self-critical training (train/self_critical.hpp; beyond the paper): the last
  // `self_critical_epochs` epochs add to every batch a policy gradient rewarded by the
  // referential check on the training scene graphs. -1: the preset's (paper 0: off).
  // Unset values (-1, 0, -1, "") take the resumed run's, else the preset's / the defaults.
  int self_critical_epochs = -1;
  int self_critical_samples = 0;  // sentences drawn per target (default 4)
  double self_critical_weight =
      -1;  // policy-gradient term against the cross-entropy (default: the preset's, cpu 20, else 1)
  std::string
      self_critical_reward;  // "check" | "listener" (self_critical.hpp); "": resumed run's, else "check"
  // Scales the reward of each draw that earns one by 1 + this times its CIDEr-D against its
  // target's references (ReferenceStyle), so that the policy keeps the references' wording.
  // -1: the resumed run's, else 0 (off).
  double self_critical_cider = -1;
  // How the style enters: "scale" (the reward) | "bonus" (SelfCriticalOptions::style_bonus).
  // "": the resumed run's, else "scale".
  std::string self_critical_style;
};

// Defaults of a preset: {epochs, lr}. "paper": 100 epochs, 1e-4.
struct PresetTraining {
  int epochs = 100;
  double lr = 1e-4;
  std::string lr_schedule = "constant";
  int self_critical_epochs = 0;  // of `epochs`, the last ones
  std::string select = "meteor";
  double self_critical_weight = 1.0;
};
// The learning rate of epoch `epoch` (0-based): `lr` for "constant"; for "cosine"
// lr * (0.02 + 0.98 * 0.5 * (1 + cos(pi * epoch / max_epoch))). Throws on another name.
double learning_rate(const std::string& schedule, double lr, int epoch, int max_epoch);
PresetTraining preset_training(const std::string& preset);

struct TrainSummary {
  int epochs_run = 0;  // in this call
  int last_epoch = 0;  // 1-based epoch reached
  int best_epoch = 0;
  double best_meteor = 0;  // validation scores of the best epoch
  double best_referential = 0;
  std::filesystem::path best_checkpoint, last_checkpoint;
  double seconds = 0;
};

class Trainer {
 public:
  // Builds the vocabulary, the model and the optimiser (or restores them from options.resume).
  // `ds` and `features` must outlive the trainer. Throws std::invalid_argument on bad options,
  // nn::CheckpointError / std::runtime_error on an unreadable resume checkpoint.
  Trainer(const data::Dataset& ds, const FeatureTable& features, TrainOptions options);
  ~Trainer();

  // Runs the remaining epochs up to options.epochs. Throws TrainingError on a non-finite loss.
  TrainSummary run();
  // One epoch (training pass, validation, log, plot, checkpoints). Returns its record.
  EpochRecord run_epoch();

  int epoch() const { return epoch_; }  // epochs completed
  int max_epoch() const { return max_epoch_; }
  std::int64_t step() const { return step_; }
  const std::vector<EpochRecord>& history() const { return history_; }
  const model::AbenConfig& config() const { return network().config(); }
  const model::Aben<float>& model() const { return network(); }
  const nn::ParamStore<float>& store() const { return params(); }
  const text::SentenceCodec& codec() const { return *bundle_.codec; }
  const TrainOptions& options() const { return options_; }
  // Token-mean losses of `pairs` (teacher forced, inference mode).
  model::Losses loss_of(const std::vector<Pair>& pairs) const;
  const std::vector<Pair>& train_pairs() const { return train_pairs_; }
  const std::vector<Pair>& val_pairs() const { return val_pairs_; }
  // The checkpoint extras (backbone id, tokenizer, relation statistics, trainer state).
  nlohmann::json checkpoint_extra() const;

 private:
  struct EpochPass;  // trainer.cpp

  void build_fresh();
  void restore(const std::filesystem::path& path);
  void restore_options(const nlohmann::json& options, const std::string& where);
  // The record beside the network in this run's model files (tokenizer, backbone, x_rel statistics).
  model::ModelRecord model_record(const text::SentenceCodec& codec) const;
  model::Aben<float>& network() const { return bundle_.network(); }
  nn::ParamStore<float>& params() const { return *bundle_.loaded.store; }
  void train_pass(EpochPass& pass);
  void train_step(std::span<const std::size_t> chunk, EpochPass& pass);
  void add_self_critical_gradient(std::span<const std::size_t> chunk, EpochPass& pass);
  // Throws TrainingError naming the epoch, the step, `what` and the last good checkpoint.
  [[noreturn]] void fail(int epoch, const std::string& what) const;
  void validate(EpochRecord& rec) const;
  void write_epoch_outputs();
  void save_checkpoints(const EpochRecord& r);
  int best_epoch() const;  // of history_, under options_.select and its floors

  const data::Dataset& ds_;
  const FeatureTable& features_;
  TrainOptions options_;
  BatchMaker batches_;
  // The network, its parameters, vocabulary and record: what a model file of the run holds, and
  // what the validation decodes with (decode_samples(), as aben-decoder does).
  model::ModelBundle bundle_;
  std::unique_ptr<nn::Adam<float>> adam_;
  std::vector<Pair> train_pairs_, val_pairs_;
  std::vector<std::size_t> val_samples_;
  std::vector<EpochRecord> history_;
  int epoch_ = 0, max_epoch_ = 0;  // the best epoch is derived from history_ (best_epoch())
  std::int64_t step_ = 0;
  std::unique_ptr<ReferenceStyle> style_;  // the training references, built at the first styled epoch
};

// Seeds of epoch `epoch`'s generators (splitmix64 of seed, epoch and a stream number).
std::uint64_t epoch_seed(std::uint64_t seed, int epoch, int stream);

}  // namespace aben::train
