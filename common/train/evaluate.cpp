#include "aben/train/evaluate.hpp"

#include <algorithm>
#include <map>
#include <sstream>
#include <stdexcept>

#include "aben/sim/referential.hpp"
#include "aben/util/atomic_file.hpp"
#include "aben/util/progress.hpp"

namespace aben::train {

namespace {

// One sample's features, copied out of the table for a DecodeInput to refer to.
struct SampleFeatures {
  Eigen::VectorXf target, source;
  Eigen::MatrixXf scene;  // (map_channels, h*w)
};

model::AbenBatch<float> decode_batch_of(const model::ModelBundle& model, const data::Dataset& ds,
                                        const FeatureTable& features, std::span<const std::size_t> samples) {
  const nn::Index px = features.map.pixels();
  std::vector<SampleFeatures> held;
  held.reserve(samples.size());
  for (std::size_t i : samples) {
    if (i >= ds.samples().size())
      throw std::out_of_range("decode: sample index " + std::to_string(i) + " outside the data set (" +
                              std::to_string(ds.samples().size()) + " samples)");
    const auto c = static_cast<nn::Index>(i);
    held.push_back({features.target.col(c), features.source.col(c),
                    features.scene.middleCols(static_cast<nn::Index>(features.scene_index[i]) * px, px)});
  }
  std::vector<model::DecodeInput> inputs;
  inputs.reserve(samples.size());
  for (std::size_t k = 0; k < samples.size(); ++k)
    inputs.push_back(
        {held[k].target, held[k].source, held[k].scene, ds.relation_features(ds.samples()[samples[k]])});
  return model.decode_batch(inputs);
}

}  // namespace

namespace {

// The chunked decode both entries share: with `every` each sample's whole candidate list (plus
// the run's drawn candidates), else only its best sentence (Aben::generate).
std::vector<std::vector<Prediction>> decode_chunks(const model::ModelBundle& model, const data::Dataset& ds,
                                                   const FeatureTable& features,
                                                   const std::vector<std::size_t>& samples,
                                                   const DecodeRun& run, bool every) {
  features.validate(ds.samples().size());
  std::vector<std::vector<Prediction>> out;
  out.reserve(samples.size());
  const std::size_t bs = static_cast<std::size_t>(std::max(1, run.batch_size));
  std::unique_ptr<ProgressBar> bar;
  if (run.progress) bar = std::make_unique<ProgressBar>(run.label, static_cast<std::int64_t>(samples.size()));
  for (std::size_t first = 0; first < samples.size(); first += bs) {
    const std::size_t n = std::min(bs, samples.size() - first);
    const std::span<const std::size_t> chunk(samples.data() + first, n);
    const auto batch = decode_batch_of(model, ds, features, chunk);
    std::vector<std::vector<model::Generation>> gens;
    if (every) {
      gens = model.network().generate_candidates(batch, run.decode);
    } else {
      for (auto& g : model.network().generate(batch, run.decode)) gens.push_back({std::move(g)});
    }
    if (gens.size() != n)
      throw std::logic_error("decode: the model returned " + std::to_string(gens.size()) +
                             " generations for " + std::to_string(n) + " samples");
    for (int k = 1; every && k <= run.sampled_candidates; ++k) {
      model::DecodeOptions draw = run.decode;
      draw.beam_width = 1;
      draw.force_beam = false;
      draw.sample = true;
      draw.temperature = run.sample_temperature;
      draw.seed = run.decode.seed + static_cast<std::uint64_t>(k);
      auto drawn = model.network().generate(batch, draw);
      for (std::size_t i = 0; i < n; ++i) {
        const bool known = std::any_of(gens[i].begin(), gens[i].end(),
                                       [&](const model::Generation& g) { return g.ids == drawn[i].ids; });
        if (!known) gens[i].push_back(std::move(drawn[i]));
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      std::vector<Prediction> ranked;
      for (auto& g : gens[i]) {
        Prediction p;
        p.sample = chunk[i];
        p.id = ds.samples()[chunk[i]].id;
        p.text = model.codec->decode(g.ids);
        p.generation = std::move(g);
        ranked.push_back(std::move(p));
      }
      out.push_back(std::move(ranked));
    }
    if (bar) bar->advance(static_cast<std::int64_t>(n));
  }
  return out;
}

}  // namespace

std::vector<std::vector<Prediction>> decode_candidates(const model::ModelBundle& model,
                                                       const data::Dataset& ds, const FeatureTable& features,
                                                       const std::vector<std::size_t>& samples,
                                                       const DecodeRun& run) {
  return decode_chunks(model, ds, features, samples, run, /*every=*/true);
}

std::vector<Prediction> decode_samples(const model::ModelBundle& model, const data::Dataset& ds,
                                       const FeatureTable& features, const std::vector<std::size_t>& samples,
                                       const DecodeRun& run) {
  auto candidates = decode_chunks(model, ds, features, samples, run, /*every=*/false);
  std::vector<Prediction> out;
  out.reserve(candidates.size());
  for (auto& c : candidates) out.push_back(std::move(c.front()));
  return out;
}

std::vector<Prediction> pick_first_passing(const data::Dataset& ds,
                                           std::vector<std::vector<Prediction>> candidates) {
  std::vector<Prediction> out;
  out.reserve(candidates.size());
  for (auto& ranked : candidates) {
    if (ranked.empty()) throw std::invalid_argument("pick_first_passing: a sample has no candidate");
    const auto& s = ds.samples()[ranked.front().sample];
    const auto& image = ds.image_of(s);
    auto chosen = ranked.begin();
    if (image.scene && s.target_id >= 0) {
      const auto passing = std::find_if(ranked.begin(), ranked.end(), [&](const Prediction& p) {
        return sim::check_reference(*image.scene, s.target_id, p.text).passes;
      });
      if (passing != ranked.end()) chosen = passing;
    }
    out.push_back(std::move(*chosen));
  }
  return out;
}

DistinctStats distinct_sentences(const data::Dataset& ds, const std::vector<Prediction>& predictions) {
  std::map<std::size_t, std::vector<const Prediction*>> by_image;
  for (const auto& p : predictions) by_image[ds.samples()[p.sample].image_index].push_back(&p);
  DistinctStats st;
  for (const auto& [image, preds] : by_image) {
    if (preds.size() < 2) continue;
    ++st.images;
    bool all = true;
    for (std::size_t a = 0; a < preds.size(); ++a)
      for (std::size_t b = a + 1; b < preds.size(); ++b) {
        ++st.pairs;
        if (preds[a]->text != preds[b]->text)
          ++st.pairs_distinct;
        else
          all = false;
      }
    if (all) ++st.images_distinct;
  }
  return st;
}

EvaluationReport evaluate_predictions(const data::Dataset& ds, std::vector<Prediction>& predictions,
                                      const metrics::ScoreOptions& options) {
  EvaluationReport report;
  std::vector<metrics::CaptionItem> items;
  items.reserve(predictions.size());
  for (auto& p : predictions) {
    const auto& s = ds.samples()[p.sample];
    items.push_back({p.id, p.text, s.references});
    const auto& image = ds.image_of(s);
    if (image.scene && s.target_id >= 0) {
      const auto r = sim::check_reference(*image.scene, s.target_id, p.text);
      p.referential = r.passes;
      p.referential_reason = r.reason;
      p.referential_outcome = sim::outcome_name(r.outcome);
      ++report.outcomes[p.referential_outcome];
      ++report.referential_checked;
      if (r.passes) ++report.referential_passed;
    }
  }
  if (!items.empty()) report.scores = metrics::score_corpus(items, options);
  if (report.referential_checked) report.scores.referential_success = report.referential_share();
  report.distinct = distinct_sentences(ds, predictions);
  return report;
}

nlohmann::json EvaluationReport::to_json() const {
  nlohmann::json j;
  j["items"] = scores.n_items;
  for (std::size_t i = 0; i < 4; ++i) j["Bleu_" + std::to_string(i + 1)] = scores.bleu[i];
  j["METEOR"] = scores.meteor;
  j["ROUGE_L"] = scores.rouge_l;
  j["CIDEr"] = scores.cider;
  j["meteor_variant"] = scores.meteor_variant;
  j["referential"] = {{"checked", referential_checked},
                      {"passed", referential_passed},
                      {"share", referential_share()},
                      {"outcomes", outcomes}};
  j["distinct"] = {{"images", distinct.images},
                   {"images_all_distinct", distinct.images_distinct},
                   {"image_share", distinct.image_share()},
                   {"target_pairs", distinct.pairs},
                   {"target_pairs_distinct", distinct.pairs_distinct},
                   {"pair_share", distinct.pair_share()}};
  return j;
}

void write_predictions_jsonl(const std::filesystem::path& path, const data::Dataset& ds,
                             const std::vector<Prediction>& predictions, const text::SentenceCodec& codec) {
  std::ostringstream out;
  for (const auto& p : predictions) {
    const auto& s = ds.samples()[p.sample];
    nlohmann::json j;
    j["id"] = p.id;
    j["image"] = ds.image_of(s).id;
    j["split"] = data::split_name(s.split);
    j["candidate"] = p.text;
    j["references"] = s.references;
    j["tokens"] = codec.tokens(p.generation.ids);
    j["ended"] = p.generation.ended;
    j["log_prob"] = p.generation.log_prob;
    if (p.referential) {
      j["referential"] = *p.referential;
      j["referential_reason"] = p.referential_reason;
      j["referential_outcome"] = p.referential_outcome;
    } else {
      j["referential"] = nullptr;
    }
    out << j.dump() << '\n';
  }
  util::write_file_atomically(path, out.str(), util::ParentFolder::kMustExist);
}

}  // namespace aben::train
