#pragma once
// Self-critical sequence training (Rennie et al., CVPR 2017) with the referential check as the
// reward: beyond the paper (docs/architecture.md, "Deviations"). Cross-entropy teaches the model
// the references' wording, but the references of a target differ in which attributes they name,
// so the most likely sentence is the vaguest one ("the cup on the shelf") and leaves a second cup
// on the same shelf unnamed. Here the model draws sentences of its own for each training target;
// those that pick out the target in the simulator's scene graph of the TRAINING image (and only
// it) are made more likely than the sample's other draws, those that do not, less likely.
// Decoding never sees a scene graph: the model learns to say what tells a target apart.
//
//   auto sc = self_critical_batch(model, batches, codec, ds, samples, options, seed);
//   model.forward_backward(sc.batch, ...)   // gradients of -sum advantage * log P(drawn)
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "aben/data/dataset.hpp"
#include "aben/metrics/cider.hpp"
#include "aben/model/aben.hpp"
#include "aben/text/sentence_codec.hpp"
#include "aben/train/batching.hpp"

namespace aben::train {

// What a drawn sentence earns. kCheck: 1 when it passes the referential check, else 0.
// kListener: the chance that a literal listener, picking uniformly among the objects the sentence
// fits, picks the target: 1 / |candidates| when the target is one of them, else 0. It also pays a
// sentence that narrows three cups down to two, so it is denser than the check.
enum class Reward { kCheck, kListener };
Reward parse_reward(const std::string& name);  // "check" | "listener"; throws std::invalid_argument
const char* reward_name(Reward r);

// The style term of the reward: CIDEr-D of a drawn sentence against its target's references, with
// the document frequencies of a fixed set of samples' references (the training split's). The
// check alone pays any wording that picks the target out, and the policy drifts to phrasings the
// references rarely use ("pick up the white mug from the table"); this term pays for their wording
// among the sentences that pick the target out.
class ReferenceStyle {
 public:
  // The references of ds.samples()[i] for each i of `samples` make the corpus.
  ReferenceStyle(const data::Dataset& ds, std::span<const std::size_t> samples);
  // Throws std::invalid_argument naming the sample when it is not one of the corpus's.
  double score(std::size_t sample, const std::string& sentence) const;

 private:
  const data::Dataset* ds_;
  metrics::CiderD cider_;
  std::unordered_map<std::size_t, std::size_t> item_of_sample_;
};

struct SelfCriticalOptions {
  Reward reward = Reward::kCheck;
  int samples = 4;           // sentences drawn per target; the baseline of each is the mean
                             // reward of the target's other draws (needs >= 2)
  double weight = 1.0;       // scale of the policy-gradient term against the cross-entropy
  double temperature = 1.0;  // sampling temperature
  // reward *= 1 + style_weight * style->score(...) for draws with a reward: the style ranks the
  // sentences that pick the target out and never pays one that does not (an added term let
  // well-worded failures outrank odd passes and the policy collapsed). 0 (or no style): off.
  double style_weight = 0.0;
  const ReferenceStyle* style = nullptr;
  // true: the style does not scale the reward but adds to the advantage of a passing draw
  // style_weight x (its score - the mean score of its target's passing draws) when that is
  // positive: the references' wording lifts a passing sentence and never pushes one down.
  bool style_bonus = false;
};

struct SelfCriticalBatch {
  model::AbenBatch<float> batch;  // the drawn sentences with weight * advantage; only those whose
                                  // advantage is not 0 and that ended with EOS
  std::size_t drawn = 0;          // sentences drawn
  std::size_t passed = 0;         // ... that passed the referential check
  double reward_sum = 0;          // their rewards (with the style term)
  double pass_share() const { return drawn ? static_cast<double>(passed) / static_cast<double>(drawn) : 0.0; }
};

// Per draw: its reward minus the mean reward of the other draws of the same target; `rewards`
// holds `group` consecutive draws per target. The advantages of a target's draws sum to 0, so a
// target whose draws all pass (or all fail) teaches nothing. Throws std::invalid_argument when
// group < 2 or rewards.size() is not a multiple of it.
std::vector<double> leave_one_out_advantages(const std::vector<double>& rewards, std::size_t group);

// The reward of `sentence` for sample's target in its image's scene graph (see Reward).
// Throws std::invalid_argument naming the sample when it has no scene graph (not simulated data).
double referential_reward(const data::Dataset& ds, std::size_t sample, const std::string& sentence,
                          Reward reward = Reward::kCheck);

// Leave-one-out advantages of `rewards` (groups of `group` draws), plus for each draw whose
// reward is 1 weight x max(0, styles[i] - the mean of styles over its group's draws rewarded 1).
// Throws std::invalid_argument as leave_one_out_advantages, or when the sizes differ.
std::vector<double> style_bonus_advantages(const std::vector<double>& rewards,
                                           const std::vector<double>& styles, std::size_t group,
                                           double weight);

// What one drawn sentence earns under `options`: referential_reward(), times the style factor
// when options.style is set (and not a bonus) and the reward is not 0.
double draw_reward(const data::Dataset& ds, std::size_t sample, const std::string& sentence,
                   const SelfCriticalOptions& options);

// The batch to train on from sentences already drawn and rewarded: draws[i] was drawn for sample
// sample_of[i], `group` consecutive draws per target. Keeps the draws whose advantage is not 0 and
// that ended with EOS, weighted by weight * advantage. `passed` is left 0: the
// caller counts the check's passes (the rewards may hold a style term).
SelfCriticalBatch weigh_draws(const BatchMaker& batches, std::span<const std::size_t> sample_of,
                              const std::vector<model::Generation>& draws, const std::vector<double>& rewards,
                              std::size_t group, double weight);

// Draws options.samples sentences for each of `samples` (indices into Dataset::samples()) from the
// model (inference mode), rewards them and returns the weighted batch to train on. The draws come
// from `seed` alone. Throws std::invalid_argument when options.samples < 2.
SelfCriticalBatch self_critical_batch(const model::Aben<float>& model, const BatchMaker& batches,
                                      const text::SentenceCodec& codec, const data::Dataset& ds,
                                      std::span<const std::size_t> samples,
                                      const SelfCriticalOptions& options, std::uint64_t seed);

}  // namespace aben::train
