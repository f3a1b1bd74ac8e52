#include "aben/train/self_critical.hpp"

#include <algorithm>
#include <stdexcept>
#include <vector>

#include "aben/metrics/tokenizer.hpp"
#include "aben/sim/referential.hpp"

namespace aben::train {

std::vector<double> leave_one_out_advantages(const std::vector<double>& rewards, std::size_t group) {
  if (group < 2 || rewards.size() % group != 0)
    throw std::invalid_argument("leave_one_out_advantages: " + std::to_string(rewards.size()) +
                                " rewards in groups of " + std::to_string(group) + " (need groups of >= 2)");
  std::vector<double> out(rewards.size());
  for (std::size_t first = 0; first < rewards.size(); first += group) {
    double sum = 0;
    for (std::size_t d = 0; d < group; ++d) sum += rewards[first + d];
    for (std::size_t d = 0; d < group; ++d) {
      const double r = rewards[first + d];
      out[first + d] = r - (sum - r) / static_cast<double>(group - 1);
    }
  }
  return out;
}

std::vector<double> style_bonus_advantages(const std::vector<double>& rewards,
                                           const std::vector<double>& styles, std::size_t group,
                                           double weight) {
  if (styles.size() != rewards.size())
    throw std::invalid_argument("style_bonus_advantages: " + std::to_string(rewards.size()) + " rewards, " +
                                std::to_string(styles.size()) + " style scores");
  std::vector<double> out = leave_one_out_advantages(rewards, group);
  for (std::size_t first = 0; first < rewards.size(); first += group) {
    double sum = 0;
    int passing = 0;
    for (std::size_t d = first; d < first + group; ++d)
      if (rewards[d] == 1.0) {
        sum += styles[d];
        ++passing;
      }
    if (passing < 2) continue;  // one passing draw has nothing to be compared with
    const double mean = sum / passing;
    for (std::size_t d = first; d < first + group; ++d)
      if (rewards[d] == 1.0) out[d] += weight * std::max(0.0, styles[d] - mean);
  }
  return out;
}

Reward parse_reward(const std::string& name) {
  if (name == "check") return Reward::kCheck;
  if (name == "listener") return Reward::kListener;
  throw std::invalid_argument("self-critical reward \"" + name + "\": expected \"check\" or \"listener\"");
}

const char* reward_name(Reward r) { return r == Reward::kCheck ? "check" : "listener"; }

double referential_reward(const data::Dataset& ds, std::size_t sample, const std::string& sentence,
                          Reward reward) {
  const data::Sample& s = ds.samples().at(sample);
  const data::ImageEntry& image = ds.image_of(s);
  if (!image.scene || s.target_id < 0)
    throw std::invalid_argument("self-critical training: sample " + s.id + " (image " + image.id +
                                ") has no scene graph to check its instructions on; it needs simulated data");
  const sim::ReferentialResult r = sim::check_reference(*image.scene, s.target_id, sentence);
  if (reward == Reward::kCheck || r.passes) return r.passes ? 1.0 : 0.0;
  const bool fits_target =
      std::find(r.candidates.begin(), r.candidates.end(), s.target_id) != r.candidates.end();
  return fits_target ? 1.0 / static_cast<double>(r.candidates.size()) : 0.0;
}

namespace {

std::vector<std::vector<std::vector<std::string>>> tokenized_references(
    const data::Dataset& ds, std::span<const std::size_t> samples) {
  std::vector<std::vector<std::vector<std::string>>> out;
  out.reserve(samples.size());
  for (std::size_t s : samples) {
    auto& refs = out.emplace_back();
    for (const auto& r : ds.samples().at(s).references) refs.push_back(metrics::tokenize(r));
  }
  return out;
}

// The referential reward of a draw times its style factor (SelfCriticalOptions::style); the
// referential reward itself when the style is off or a bonus to the advantage instead.
double styled(double referential, std::size_t sample, const std::string& sentence,
              const SelfCriticalOptions& options) {
  if (referential == 0.0 || !options.style || options.style_weight <= 0 || options.style_bonus)
    return referential;
  return referential * (1.0 + options.style_weight * options.style->score(sample, sentence));
}

// The batch of the draws whose advantage is not 0 and that ended with EOS, weighted by
// weight * advantage.
SelfCriticalBatch weigh_with_advantages(const BatchMaker& batches, std::span<const std::size_t> sample_of,
                                        const std::vector<model::Generation>& draws,
                                        const std::vector<double>& rewards,
                                        const std::vector<double>& advantage, double weight) {
  if (sample_of.size() != draws.size() || rewards.size() != draws.size() || advantage.size() != draws.size())
    throw std::invalid_argument("weigh_draws: " + std::to_string(draws.size()) + " draws, " +
                                std::to_string(sample_of.size()) + " sample indices, " +
                                std::to_string(rewards.size()) + " rewards, " +
                                std::to_string(advantage.size()) + " advantages");
  SelfCriticalBatch out;
  out.drawn = draws.size();
  std::vector<std::size_t> kept_samples;
  std::vector<float> weights;
  for (std::size_t i = 0; i < draws.size(); ++i) {
    out.reward_sum += rewards[i];
    if (advantage[i] == 0.0 || !draws[i].ended) continue;  // a cut sentence has no EOS to train on
    kept_samples.push_back(sample_of[i]);
    out.batch.tokens.push_back(draws[i].ids);
    weights.push_back(static_cast<float>(weight * advantage[i]));
  }
  auto tokens = std::move(out.batch.tokens);
  out.batch = batches.samples(kept_samples);
  out.batch.tokens = std::move(tokens);
  out.batch.weights = std::move(weights);
  return out;
}

}  // namespace

ReferenceStyle::ReferenceStyle(const data::Dataset& ds, std::span<const std::size_t> samples)
    : ds_(&ds), cider_(tokenized_references(ds, samples)) {
  for (std::size_t i = 0; i < samples.size(); ++i) item_of_sample_.emplace(samples[i], i);
}

double ReferenceStyle::score(std::size_t sample, const std::string& sentence) const {
  const auto it = item_of_sample_.find(sample);
  if (it == item_of_sample_.end())
    throw std::invalid_argument(
        "self-critical style reward: sample " +
        (sample < ds_->samples().size() ? ds_->samples()[sample].id : std::to_string(sample)) +
        " is not among the " + std::to_string(cider_.size()) + " samples whose references it scores against");
  return cider_.score(it->second, metrics::tokenize(sentence));
}

double draw_reward(const data::Dataset& ds, std::size_t sample, const std::string& sentence,
                   const SelfCriticalOptions& options) {
  return styled(referential_reward(ds, sample, sentence, options.reward), sample, sentence, options);
}

SelfCriticalBatch self_critical_batch(const model::Aben<float>& model, const BatchMaker& batches,
                                      const text::SentenceCodec& codec, const data::Dataset& ds,
                                      std::span<const std::size_t> samples,
                                      const SelfCriticalOptions& options, std::uint64_t seed) {
  if (options.samples < 2)
    throw std::invalid_argument(
        "self-critical training: draw at least 2 sentences per target (the baseline of "
        "each is the others' mean reward), got " +
        std::to_string(options.samples));
  const auto k = static_cast<std::size_t>(options.samples);
  std::vector<std::size_t> repeated;
  repeated.reserve(samples.size() * k);
  for (std::size_t s : samples)
    for (std::size_t d = 0; d < k; ++d) repeated.push_back(s);
  model::DecodeOptions draw;
  draw.sample = true;
  draw.temperature = options.temperature;
  draw.seed = seed;
  const std::vector<model::Generation> gens = model.generate(batches.samples(repeated), draw);

  std::vector<double> reward(gens.size(), 0.0);
  std::vector<double> style(gens.size(), 0.0);  // style_bonus: the passing draws' style scores
  const bool bonus = options.style_bonus && options.style && options.style_weight > 0;
  std::size_t passed = 0;
  for (std::size_t i = 0; i < gens.size(); ++i) {
    if (!gens[i].ended) continue;  // a cut sentence earns nothing
    const std::string sentence = codec.decode(gens[i].ids);
    const double referential = referential_reward(ds, repeated[i], sentence, options.reward);
    passed += referential == 1.0 ? 1 : 0;
    reward[i] = styled(referential, repeated[i], sentence, options);
    if (bonus && referential == 1.0) style[i] = options.style->score(repeated[i], sentence);
  }
  SelfCriticalBatch out =
      bonus ? weigh_with_advantages(batches, repeated, gens, reward,
                                    style_bonus_advantages(reward, style, k, options.style_weight),
                                    options.weight)
            : weigh_draws(batches, repeated, gens, reward, k, options.weight);
  out.passed = passed;
  return out;
}

SelfCriticalBatch weigh_draws(const BatchMaker& batches, std::span<const std::size_t> sample_of,
                              const std::vector<model::Generation>& draws, const std::vector<double>& rewards,
                              std::size_t group, double weight) {
  return weigh_with_advantages(batches, sample_of, draws, rewards, leave_one_out_advantages(rewards, group),
                               weight);
}

}  // namespace aben::train
