#include "aben/train/trainer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <type_traits>

#include "aben/model/model_bundle.hpp"
#include "aben/nn/checkpoint.hpp"
#include "aben/text/embedding_io.hpp"
#include "aben/text/skipgram.hpp"
#include "aben/text/tokenizer.hpp"
#include "aben/text/wordpiece_trainer.hpp"
#include "aben/train/evaluate.hpp"
#include "aben/train/loss_plot.hpp"
#include "aben/train/self_critical.hpp"
#include "aben/util/log.hpp"
#include "aben/util/progress.hpp"

namespace aben::train {

namespace fs = std::filesystem;

Schedule parse_schedule(const std::string& name) {
  if (name == "tf") return Schedule::kTeacherForcing;
  if (name == "ss") return Schedule::kScheduledSampling;
  throw std::invalid_argument("schedule \"" + name +
                              "\": expected \"tf\" (teacher forcing) or \"ss\" (scheduled sampling)");
}

const char* schedule_name(Schedule s) { return s == Schedule::kTeacherForcing ? "tf" : "ss"; }

double teacher_forcing_probability(Schedule s, int epoch, int max_epoch) {
  if (s == Schedule::kTeacherForcing || max_epoch <= 0) return 1.0;
  return static_cast<double>(max_epoch - epoch) / static_cast<double>(max_epoch);
}

PresetTraining preset_training(const std::string& preset) {
  if (preset == "paper") return {100, 1e-4, "constant", 0, "meteor"};
  if (preset == "cpu") return {40, 1e-3, "cosine", 10, "referential", 20.0};
  // The paper's recipe at the cpu preset's size: cross-entropy only (TF or SS by --schedule), the
  // epoch of the best validation METEOR, no self-critical phase; the cpu preset's 40 epochs of
  // cosine-decayed 1e-3, the budget that size trains in (docs/architecture.md).
  if (preset == "table") return {40, 1e-3, "cosine", 0, "meteor"};
  if (preset == "tiny") return {2, 3e-3, "constant", 0, "meteor"};
  throw std::invalid_argument("preset \"" + preset +
                              "\": expected \"paper\", \"cpu\", \"table\" or \"tiny\"");
}

double learning_rate(const std::string& schedule, double lr, int epoch, int max_epoch) {
  if (schedule == "constant") return lr;
  if (schedule == "cosine") {
    constexpr double kPi = 3.14159265358979323846;
    const double t = max_epoch > 0 ? static_cast<double>(epoch) / max_epoch : 0.0;
    return lr * (0.02 + 0.98 * 0.5 * (1.0 + std::cos(kPi * t)));
  }
  throw std::invalid_argument("learning-rate schedule \"" + schedule +
                              "\": expected \"constant\" or \"cosine\"");
}

std::uint64_t epoch_seed(std::uint64_t seed, int epoch, int stream) {
  nn::Rng r(seed ^ (0x9e3779b97f4a7c15ULL * static_cast<std::uint64_t>(epoch + 1)) ^
            (0xd1b54a32d192ed03ULL * static_cast<std::uint64_t>(stream + 1)));
  r.next_u64();
  return r.next_u64();
}

namespace {

// The options a checkpoint records and a resume takes back as they are: visit(key, member), or,
// for a key that checkpoints of older runs lack, visit(key, member, what those runs did). The
// schedule and the self-critical settings have rules of their own (Trainer::restore_options()).
template <typename Options, typename Visit>
void visit_stored_options(Options& o, Visit&& visit) {
  visit("preset", o.preset);
  visit("model", o.model, std::string("aben"));
  visit("epochs", o.epochs);
  visit("batch_size", o.batch_size);
  visit("lr", o.lr);
  visit("beta1", o.beta1);
  visit("beta2", o.beta2);
  visit("clip_norm", o.clip_norm);
  visit("lr_schedule", o.lr_schedule, std::string("constant"));
  visit("embedding", o.embedding);
  visit("freeze_embedding", o.freeze_embedding);
  visit("vocab_size", o.vocab_size);
  visit("seed", o.seed);
  visit("max_val_samples", o.max_val_samples);
  visit("val_beam_width", o.val_beam_width, 1);  // greedy
  visit("select", o.select, std::string("meteor"));
}

nlohmann::json options_to_json(const TrainOptions& o) {
  nlohmann::json j = {{"schedule", schedule_name(o.schedule)},
                      {"self_critical_epochs", o.self_critical_epochs},
                      {"self_critical_samples", o.self_critical_samples},
                      {"self_critical_weight", o.self_critical_weight},
                      {"self_critical_reward", o.self_critical_reward},
                      {"self_critical_cider", o.self_critical_cider},
                      {"self_critical_style", o.self_critical_style},
                      {"select_min_meteor", o.select_min_meteor},
                      {"select_min_bleu4", o.select_min_bleu4}};
  visit_stored_options(o, [&](const char* key, const auto& value, const auto&...) { j[key] = value; });
  return j;
}

nn::AdamOptions adam_options(const TrainOptions& o) {
  nn::AdamOptions ao;
  ao.lr = o.lr;
  ao.beta1 = o.beta1;
  ao.beta2 = o.beta2;
  return ao;
}

// The preset's network with the options' overrides, sized to the features.
model::AbenConfig model_config(const TrainOptions& o, const FeatureTable& f) {
  model::AbenConfig config = model::AbenConfig::preset(o.preset);
  config.architecture = o.model;
  if (o.hidden > 0) config.hidden = o.hidden;
  if (o.embed > 0) config.embed = o.embed;
  if (o.gen_hidden > 0) config.gen_hidden = o.gen_hidden;
  if (o.vab_channels > 0) config.vab_channels = o.vab_channels;
  if (o.lstm_layers > 0) config.lstm_layers = o.lstm_layers;
  if (o.context > 0) config.context = o.context;
  if (o.dropout >= 0) config.dropout = o.dropout;
  if (o.feature_dropout >= 0) config.feature_dropout = o.feature_dropout;
  if (o.standardise_features >= 0) config.standardise_features = o.standardise_features != 0;
  if (o.vab_avg_pool >= 0) config.vab_avg_pool = o.vab_avg_pool != 0;
  if (o.neighbourhood >= 0) config.neighbourhood = o.neighbourhood != 0;
  config.target_dim = f.target.rows();
  config.source_dim = f.source.rows();
  config.map_channels = f.scene.rows();
  config.map_h = f.map.h;
  config.map_w = f.map.w;
  config.embedding = o.embedding;
  config.freeze_embedding = o.freeze_embedding;
  return config;
}

// The tokenizer of a fresh run and, for "bert" and "word-skipgram", its embedding matrix.
struct TextModel {
  std::unique_ptr<text::SentenceCodec> codec;
  std::optional<Eigen::MatrixXf> embedding;
};

TextModel make_text_model(const TrainOptions& o, const std::vector<std::string>& refs, nn::Index embed) {
  TextModel t;
  if (o.embedding == "subword") {
    text::WordpieceTrainerOptions wo;
    wo.vocab_size = o.vocab_size;
    t.codec = std::make_unique<text::SentenceCodec>(text::SentenceCodec::Kind::kWordPiece,
                                                    text::train_wordpiece(refs, wo));
  } else if (o.embedding == "bert") {
    if (o.bert_vocab.empty() || o.bert_embeddings.empty())
      throw std::invalid_argument("--embedding bert needs --bert-vocab vocab.txt and --bert-embeddings FILE");
    // BERT's vocabulary cut to the tokens of the training references (text::used_token_ids):
    // the references split as they would over all 30,522, and the output layers stay small.
    const text::FullTokenizer bert(text::Vocabulary::load(o.bert_vocab.string()));
    const Eigen::MatrixXf vectors = text::load_embeddings(o.bert_embeddings.string(), bert.vocab());
    const std::vector<int> kept = text::used_token_ids(bert, refs);
    std::vector<std::string> tokens;
    Eigen::MatrixXf embedding(vectors.rows(), static_cast<Eigen::Index>(kept.size()));
    for (std::size_t i = 0; i < kept.size(); ++i) {
      tokens.push_back(bert.vocab().token(kept[i]));
      embedding.col(static_cast<Eigen::Index>(i)) = vectors.col(kept[i]);
    }
    t.embedding = std::move(embedding);
    t.codec = std::make_unique<text::SentenceCodec>(text::SentenceCodec::Kind::kWordPiece,
                                                    text::Vocabulary(std::move(tokens)));
  } else if (o.embedding == "word-skipgram") {
    auto vocab = text::build_word_vocab(refs);
    t.codec = std::make_unique<text::SentenceCodec>(text::SentenceCodec::Kind::kWord, vocab);
    text::SkipGramOptions so;
    so.dim = static_cast<int>(embed);
    so.epochs = o.skipgram_epochs;
    so.seed = o.seed;
    t.embedding = text::train_skipgram(text::WordTokenizer(vocab), refs, so);
  } else {
    throw std::invalid_argument("--embedding \"" + o.embedding +
                                "\": expected \"subword\", \"bert\" or \"word-skipgram\"");
  }
  return t;
}

template <typename T>
T get_key(const nlohmann::json& j, const std::string& key, const std::string& where) {
  if (!j.contains(key)) throw std::runtime_error(where + ": missing key \"" + key + "\"");
  try {
    return j.at(key).get<T>();
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(where + ": key \"" + key + "\" has the wrong type: " + e.what());
  }
}

std::vector<std::string> training_references(const data::Dataset& ds) {
  std::vector<std::string> refs;
  for (const auto* s : ds.samples(data::Split::kTrain))
    for (const auto& r : s->references) refs.push_back(r);
  if (refs.empty()) throw std::invalid_argument("training: the data set has no training references");
  return refs;
}

// First non-finite parameter or buffer, or "" when all are finite.
std::string first_non_finite(const nn::ParamStore<float>& store) {
  for (nn::Index id = 0; id < static_cast<nn::Index>(store.entries().size()); ++id) {
    const auto v = store.value(id);
    if (!v.allFinite()) return store.entry(id).name;
  }
  return {};
}

std::string format_losses(const model::Losses& l) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "L_v %.3f L_l %.3f L_g %.3f", l.visual, l.linguistic, l.generation);
  return buf;
}

struct LossSum {
  double v = 0, l = 0, g = 0;
  double tokens = 0;
  void add(const model::Losses& x) {
    const double t = static_cast<double>(std::max<nn::Index>(x.tokens, 1));
    v += x.visual * t;
    l += x.linguistic * t;
    g += x.generation * t;
    tokens += t;
  }
  model::Losses mean() const {
    model::Losses m;
    if (tokens > 0) {
      m.visual = v / tokens;
      m.linguistic = l / tokens;
      m.generation = g / tokens;
    }
    m.tokens = static_cast<nn::Index>(tokens);
    return m;
  }
};

}  // namespace

Trainer::Trainer(const data::Dataset& ds, const FeatureTable& features, TrainOptions options)
    : ds_(ds), features_(features), options_(std::move(options)), batches_(ds, features) {
  if (options_.out_dir.empty()) throw std::invalid_argument("training: no output folder given (--out)");
  if (options_.self_critical_samples == 1)
    throw std::invalid_argument(
        "training: self-critical training draws at least 2 sentences per target (the "
        "baseline of each is the others' mean reward), got 1");
  if (options_.batch_size < 1)
    throw std::invalid_argument("training: batch size must be >= 1, got " +
                                std::to_string(options_.batch_size));
  if (options_.eval_batch_size < 1) options_.eval_batch_size = 64;
  if (!(options_.beta1 >= 0 && options_.beta1 < 1) || !(options_.beta2 >= 0 && options_.beta2 < 1))
    throw std::invalid_argument("training: Adam betas must be in [0, 1)");
  fs::create_directories(options_.out_dir);
  if (!options_.resume.empty())
    restore(options_.resume);
  else
    build_fresh();
  batches_.set_neighbourhood(bundle_.config().neighbourhood);  // as the model (or the resumed one) reads x_f
  if (options_.select != "meteor" && options_.select != "referential")
    throw std::invalid_argument("training: --select \"" + options_.select +
                                "\": expected \"meteor\" or \"referential\"");
  if (options_.val_beam_width < 1)
    throw std::invalid_argument("training: the validation beam width must be >= 1, got " +
                                std::to_string(options_.val_beam_width));
  if (options_.self_critical_samples <= 0) options_.self_critical_samples = 4;
  if (options_.self_critical_weight < 0) options_.self_critical_weight = 1.0;
  if (options_.self_critical_reward.empty()) options_.self_critical_reward = "check";
  (void)parse_reward(options_.self_critical_reward);  // validates the name
  if (options_.self_critical_cider < 0) options_.self_critical_cider = 0.0;
  if (options_.self_critical_style.empty()) options_.self_critical_style = "scale";
  if (options_.self_critical_style != "scale" && options_.self_critical_style != "bonus")
    throw std::invalid_argument("training: self-critical style \"" + options_.self_critical_style +
                                "\": expected \"scale\" or \"bonus\"");
  if (options_.select_min_meteor < 0) options_.select_min_meteor = 0.0;
  if (options_.select_min_bleu4 < 0) options_.select_min_bleu4 = 0.0;
  if (options_.self_critical_epochs > max_epoch_)
    throw std::invalid_argument("training: " + std::to_string(options_.self_critical_epochs) +
                                " self-critical epochs of a " + std::to_string(max_epoch_) + "-epoch run");
  const nn::Index max_len = network().config().max_length;
  std::size_t cut_train = 0, cut_val = 0;
  train_pairs_ = make_pairs(ds_, data::Split::kTrain, codec(), max_len, &cut_train);
  val_pairs_ = make_pairs(ds_, data::Split::kVal, codec(), max_len, &cut_val);
  if (train_pairs_.empty()) throw std::invalid_argument("training: the data set has no training pairs");
  if (cut_train + cut_val > 0)
    log::warn("training: ", cut_train + cut_val, " references longer than ", max_len, " subwords were cut");
  val_samples_ = split_samples(ds_, data::Split::kVal);
  if (options_.max_val_samples > 0 &&
      val_samples_.size() > static_cast<std::size_t>(options_.max_val_samples))
    val_samples_.resize(static_cast<std::size_t>(options_.max_val_samples));
  codec().vocab().save((options_.out_dir / "vocab.txt").string());
  log::info("training: ", train_pairs_.size(), " training pairs, ", val_pairs_.size(), " validation pairs, ",
            val_samples_.size(), " validation samples decoded per epoch; vocabulary ", codec().vocab_size(),
            " tokens (", options_.embedding, "); model ", network().config().architecture, ", ",
            params().trainable_count(), " trainable parameters; epochs ", epoch_, " -> ", max_epoch_);
}

Trainer::~Trainer() = default;

void Trainer::build_fresh() {
  const PresetTraining pt = preset_training(options_.preset);
  if (options_.epochs <= 0) options_.epochs = pt.epochs;
  if (options_.lr <= 0) options_.lr = pt.lr;
  if (options_.lr_schedule.empty()) options_.lr_schedule = pt.lr_schedule;
  if (options_.self_critical_epochs < 0) options_.self_critical_epochs = pt.self_critical_epochs;
  if (options_.select.empty()) options_.select = pt.select;
  if (options_.self_critical_weight < 0) options_.self_critical_weight = pt.self_critical_weight;
  (void)learning_rate(options_.lr_schedule, 1.0, 0, 1);  // validates the name
  max_epoch_ = options_.epochs;

  model::AbenConfig config = model_config(options_, features_);
  const TextModel text = make_text_model(options_, training_references(ds_), config.embed);
  if (options_.embedding == "subword") config.freeze_embedding = false;  // nothing given to keep fixed
  config.fit_vocabulary(text.codec->vocab_size(), text.codec->special());
  if (text.embedding && text.embedding->rows() != config.embed) config.embedding_dim = text.embedding->rows();
  config.validate();

  model::LoadedModel net;
  net.store = std::make_unique<nn::ParamStore<float>>(options_.seed);
  net.model = std::make_unique<model::Aben<float>>(config, *net.store);
  if (text.embedding) net.model->set_embedding(*text.embedding, config.freeze_embedding);
  if (config.standardise_features) {
    const auto train = split_samples(ds_, data::Split::kTrain);
    const FeatureStatistics st = config.neighbourhood
                                     ? visual_statistics(BatchMaker(ds_, features_, true).samples(train))
                                     : feature_statistics(features_, train);
    net.model->set_feature_statistics(st.mean, st.std);
  }
  net.config = net.model->config();
  net.vocabulary = text.codec->vocab().tokens();
  net.extra = model_record(*text.codec).to_json();
  bundle_ = model::make_model_bundle(std::move(net), "", "training");
  adam_ = std::make_unique<nn::Adam<float>>(params(), adam_options(options_));
}

void Trainer::restore_options(const nlohmann::json& o, const std::string& where) {
  // The run's settings come from the checkpoint; --epochs may extend it, --lr may change it.
  const int requested_epochs = options_.epochs;
  const double requested_lr = options_.lr;
  visit_stored_options(options_, [&](const char* key, auto& value, const auto&... older_runs) {
    using T = std::remove_reference_t<decltype(value)>;
    value = o.contains(key) || sizeof...(older_runs) == 0 ? get_key<T>(o, key, where) : T(older_runs...);
  });
  options_.schedule = parse_schedule(get_key<std::string>(o, "schedule", where));
  // Self-critical settings: absent in checkpoints of older runs (off); the command line may set them.
  if (options_.self_critical_epochs < 0)
    options_.self_critical_epochs =
        o.contains("self_critical_epochs") ? get_key<int>(o, "self_critical_epochs", where) : 0;
  if (options_.self_critical_samples <= 0 && o.contains("self_critical_samples"))
    options_.self_critical_samples = get_key<int>(o, "self_critical_samples", where);
  if (options_.self_critical_weight < 0 && o.contains("self_critical_weight"))
    options_.self_critical_weight = get_key<double>(o, "self_critical_weight", where);
  if (options_.self_critical_reward.empty() && o.contains("self_critical_reward"))
    options_.self_critical_reward = get_key<std::string>(o, "self_critical_reward", where);
  if (options_.self_critical_style.empty() && o.contains("self_critical_style"))
    options_.self_critical_style = get_key<std::string>(o, "self_critical_style", where);
  if (options_.self_critical_cider < 0 && o.contains("self_critical_cider"))
    options_.self_critical_cider = get_key<double>(o, "self_critical_cider", where);
  if (options_.select_min_meteor < 0 && o.contains("select_min_meteor"))
    options_.select_min_meteor = get_key<double>(o, "select_min_meteor", where);
  if (options_.select_min_bleu4 < 0 && o.contains("select_min_bleu4"))
    options_.select_min_bleu4 = get_key<double>(o, "select_min_bleu4", where);
  if (requested_epochs > 0) options_.epochs = requested_epochs;
  if (requested_lr > 0) options_.lr = requested_lr;
  max_epoch_ = options_.epochs;
}

void Trainer::restore(const fs::path& path) {
  model::LoadedModel lm = model::load_model(path);
  const std::string where = "resume checkpoint " + path.string();
  if (!lm.has_optimizer_state)
    throw std::runtime_error(where + ": has no optimiser state (resume from last.ckpt, not best.ckpt)");
  if (!lm.extra.contains("trainer"))
    throw std::runtime_error(where + ": has no trainer state (extra[\"trainer\"])");
  const nlohmann::json t = lm.extra.at("trainer");
  const nlohmann::json o = get_key<nlohmann::json>(t, "options", where);
  const model::ModelRecord record = model::ModelRecord::from_json(lm.extra, where);
  if (record.backbone_id != features_.backbone_id)
    throw std::runtime_error(where + ": was trained on features of backbone " + record.backbone_id +
                             ", the feature table is from " + features_.backbone_id);
  restore_options(o, where);
  bundle_ = model::make_model_bundle(std::move(lm), "", where);
  adam_ = std::make_unique<nn::Adam<float>>(params(), adam_options(options_));
  adam_->set_steps(bundle_.loaded.adam_steps);
  epoch_ = get_key<int>(t, "epoch", where);
  step_ = get_key<std::int64_t>(t, "step", where);
  history_.clear();
  for (const auto& r : get_key<nlohmann::json>(t, "history", where))
    history_.push_back(epoch_record_from_json(r));
  if (static_cast<int>(history_.size()) != epoch_)
    throw std::runtime_error(where + ": history has " + std::to_string(history_.size()) +
                             " epochs, state says " + std::to_string(epoch_));
  log::info("training: resumed ", path.string(), " at epoch ", epoch_, ", step ", step_);
}

model::ModelRecord Trainer::model_record(const text::SentenceCodec& codec) const {
  model::ModelRecord record;
  record.tokenizer = codec.kind_name();
  record.backbone_id = features_.backbone_id;
  record.relation_stats = ds_.relation_stats();
  return record;
}

nlohmann::json Trainer::checkpoint_extra() const {
  nlohmann::json extra = model_record(codec()).to_json();
  nlohmann::json hist = nlohmann::json::array();
  for (const auto& r : history_) hist.push_back(to_json(r));
  extra["trainer"] = {{"options", options_to_json(options_)},
                      {"epoch", epoch_},
                      {"step", step_},
                      {"adam_steps", adam_->steps()},
                      {"best_epoch", best_epoch()},  // for readers; resume derives it
                      {"history", hist}};
  return extra;
}

model::Losses Trainer::loss_of(const std::vector<Pair>& pairs) const {
  LossSum sum;
  const std::size_t bs = static_cast<std::size_t>(options_.eval_batch_size);
  std::vector<std::size_t> order(pairs.size());
  std::iota(order.begin(), order.end(), 0);
  for (std::size_t first = 0; first < pairs.size(); first += bs) {
    const std::size_t n = std::min(bs, pairs.size() - first);
    sum.add(network().evaluate(batches_.pairs(pairs, std::span<const std::size_t>(order.data() + first, n))));
  }
  return sum.mean();
}

// What the optimiser steps of one epoch's training pass share and add up.
struct Trainer::EpochPass {
  int epoch = 0;  // 1-based
  double lr = 0;
  nn::Rng rng;  // scheduled-sampling coins, dropout, self-critical draws
  model::TrainStepOptions step;
  std::optional<SelfCriticalOptions> self_critical;  // set in the self-critical epochs
  LossSum sum;
  std::size_t drawn = 0;  // self-critical sentences drawn, and their rewards
  double reward_sum = 0;
};

void Trainer::fail(int epoch, const std::string& what) const {
  const std::string last_good = history_.empty() ? std::string("none (no epoch completed)")
                                                 : (options_.out_dir / "last.ckpt").string() + " (epoch " +
                                                       std::to_string(history_.back().epoch) + ")";
  throw TrainingError("training stopped at epoch " + std::to_string(epoch) + ", step " +
                      std::to_string(step_ + 1) + ": " + what + "; the last good checkpoint is " + last_good);
}

// Adds to the gradients the policy gradient of sentences drawn for the batch's targets.
void Trainer::add_self_critical_gradient(std::span<const std::size_t> chunk, EpochPass& pass) {
  std::vector<std::size_t> targets;
  for (std::size_t i : chunk) targets.push_back(train_pairs_[i].sample);
  std::sort(targets.begin(), targets.end());
  targets.erase(std::unique(targets.begin(), targets.end()), targets.end());
  const SelfCriticalBatch sc = self_critical_batch(network(), batches_, codec(), ds_, targets,
                                                   *pass.self_critical, pass.rng.next_u64());
  model::TrainStepOptions policy;
  policy.branches = {0.0, 0.0, 1.0};  // the drawn sentences train P_g, the policy, alone
  const model::Losses pg = network().forward_backward(sc.batch, policy, pass.rng);
  if (!std::isfinite(pg.total()))
    fail(pass.epoch, "non-finite self-critical loss (" + format_losses(pg) + ")");
  pass.drawn += sc.drawn;
  pass.reward_sum += sc.reward_sum;
}

// One optimiser step on the pairs train_pairs_[chunk]; stops the run on a non-finite value.
void Trainer::train_step(std::span<const std::size_t> chunk, EpochPass& pass) {
  const auto batch = batches_.pairs(train_pairs_, chunk);
  params().zero_grad();
  const model::Losses l = network().forward_backward(batch, pass.step, pass.rng);
  if (!std::isfinite(l.visual) || !std::isfinite(l.linguistic) || !std::isfinite(l.generation))
    fail(pass.epoch, "non-finite loss (" + format_losses(l) + ")");
  if (pass.self_critical) add_self_critical_gradient(chunk, pass);
  const double norm =
      options_.clip_norm > 0 ? nn::clip_grad_norm(params(), options_.clip_norm) : params().grad_norm();
  if (!std::isfinite(norm)) fail(pass.epoch, "non-finite gradient norm");
  adam_->step();
  ++step_;
  if (const std::string bad = first_non_finite(params()); !bad.empty())
    fail(pass.epoch, "parameter " + bad + " became non-finite after the optimiser step (learning rate " +
                         std::to_string(pass.lr) + ")");
  pass.sum.add(l);
}

void Trainer::train_pass(EpochPass& pass) {
  const int e = pass.epoch - 1;
  std::vector<std::size_t> order(train_pairs_.size());
  std::iota(order.begin(), order.end(), 0);
  nn::Rng shuffle(epoch_seed(options_.seed, e, 0));
  for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[shuffle.below(i)]);
  std::unique_ptr<ProgressBar> bar;
  if (options_.progress)
    bar = std::make_unique<ProgressBar>(
        "epoch " + std::to_string(pass.epoch) + "/" + std::to_string(max_epoch_),
        static_cast<std::int64_t>(order.size()));
  const std::size_t bs = static_cast<std::size_t>(options_.batch_size);
  for (std::size_t first = 0; first < order.size(); first += bs) {
    const std::size_t n = std::min(bs, order.size() - first);
    train_step(std::span<const std::size_t>(order.data() + first, n), pass);
    if (!bar) continue;
    const std::string reward_note =
        pass.self_critical
            ? " reward " + std::to_string(pass.reward_sum / static_cast<double>(pass.drawn)).substr(0, 5)
            : std::string();
    bar->advance(static_cast<std::int64_t>(n), format_losses(pass.sum.mean()) + reward_note);
  }
}

// Validation: loss (teacher forced) and beam decoding scored with METEOR, BLEU-4, CIDEr and the
// referential check.
void Trainer::validate(EpochRecord& rec) const {
  if (!val_pairs_.empty()) {
    const model::Losses v = loss_of(val_pairs_);
    rec.val_visual = v.visual;
    rec.val_linguistic = v.linguistic;
    rec.val_generation = v.generation;
  }
  if (!val_samples_.empty()) {
    DecodeRun run;
    run.batch_size = options_.eval_batch_size;
    run.decode.beam_width = options_.val_beam_width;
    auto preds = decode_samples(bundle_, ds_, features_, val_samples_, run);
    metrics::ScoreOptions so;
    so.threads = 2;
    const EvaluationReport report = evaluate_predictions(ds_, preds, so);
    rec.val_meteor = report.scores.meteor;
    rec.val_bleu4 = report.scores.bleu[3];
    rec.val_cider = report.scores.cider;
    rec.val_referential = report.referential_share();
  }
}

// The checkpoints, train_log.csv and loss.png after the latest epoch of history_.
void Trainer::write_epoch_outputs() {
  save_checkpoints(history_.back());
  write_csv(options_.out_dir / "train_log.csv", history_);
  LossPlotOptions plot;
  plot.marked_epoch = best_epoch();
  plot.marked_label = "best.ckpt (" + options_.select + ")";
  plot.self_critical_from =
      options_.self_critical_epochs > 0 ? max_epoch_ - options_.self_critical_epochs + 1 : 0;
  save_loss_plot(options_.out_dir / "loss.png", history_, plot);
}

EpochRecord Trainer::run_epoch() {
  const auto t0 = std::chrono::steady_clock::now();
  const int e = epoch_;  // 0-based index of this epoch
  EpochRecord rec;
  rec.epoch = e + 1;
  rec.teacher_forcing = teacher_forcing_probability(options_.schedule, e, max_epoch_);

  EpochPass pass;
  pass.epoch = rec.epoch;
  pass.rng = nn::Rng(epoch_seed(options_.seed, e, 1));
  pass.lr = learning_rate(options_.lr_schedule, options_.lr, e, max_epoch_);
  adam_->set_lr(pass.lr);
  pass.step.teacher_forcing = rec.teacher_forcing;
  pass.step.training = true;
  const bool self_critical = e >= max_epoch_ - options_.self_critical_epochs;
  if (self_critical) {
    SelfCriticalOptions sco;
    sco.samples = options_.self_critical_samples;
    sco.weight = options_.self_critical_weight;
    sco.reward = parse_reward(options_.self_critical_reward);
    if (options_.self_critical_cider > 0) {
      if (!style_) style_ = std::make_unique<ReferenceStyle>(ds_, split_samples(ds_, data::Split::kTrain));
      sco.style = style_.get();
      sco.style_weight = options_.self_critical_cider;
      sco.style_bonus = options_.self_critical_style == "bonus";
    }
    pass.self_critical = sco;
  }
  train_pass(pass);
  const model::Losses train_mean = pass.sum.mean();
  rec.train_visual = train_mean.visual;
  rec.train_linguistic = train_mean.linguistic;
  rec.train_generation = train_mean.generation;
  rec.train_reward = pass.drawn ? pass.reward_sum / static_cast<double>(pass.drawn) : 0.0;

  validate(rec);
  rec.step = step_;
  rec.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ++epoch_;
  history_.push_back(rec);
  write_epoch_outputs();
  log::info("epoch ", rec.epoch, "/", max_epoch_, ": train ", rec.train_total(), " (",
            format_losses(train_mean), "), val ", rec.val_total(), ", val METEOR ", rec.val_meteor,
            ", BLEU-4 ", rec.val_bleu4, ", CIDEr ", rec.val_cider, ", referential ", rec.val_referential,
            ", eps ", rec.teacher_forcing,
            self_critical ? ", self-critical reward " + std::to_string(rec.train_reward) : std::string(),
            ", ", rec.seconds, " s");
  return rec;
}

int Trainer::best_epoch() const {
  return train::best_epoch(history_, options_.select,
                           {options_.select_min_meteor, options_.select_min_bleu4});
}

void Trainer::save_checkpoints(const EpochRecord& r) {
  const bool best = best_epoch() == r.epoch;
  const nlohmann::json extra = checkpoint_extra();
  const auto& vocab = codec().vocab().tokens();
  if (best)
    model::save_model(options_.out_dir / "best.ckpt", network().config(), vocab, params(), extra, nullptr);
  model::save_model(options_.out_dir / "last.ckpt", network().config(), vocab, params(), extra, adam_.get());
}

TrainSummary Trainer::run() {
  const auto t0 = std::chrono::steady_clock::now();
  TrainSummary s;
  while (epoch_ < max_epoch_) {
    run_epoch();
    ++s.epochs_run;
  }
  s.last_epoch = epoch_;
  s.best_epoch = best_epoch();
  if (s.best_epoch > 0) {
    const EpochRecord& b =
        history_[static_cast<std::size_t>(s.best_epoch - 1)];  // epochs are 1-based, in order
    s.best_meteor = b.val_meteor;
    s.best_referential = b.val_referential;
  }
  s.best_checkpoint = options_.out_dir / "best.ckpt";
  s.last_checkpoint = options_.out_dir / "last.ckpt";
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

}  // namespace aben::train
