#include "decoder/decoder.hpp"

#include <chrono>
#include <fstream>
#include <iterator>

#include "aben/text/special_tokens.hpp"
#include "aben/util/hash.hpp"
#include "aben/util/log.hpp"

namespace aben::decoder {
namespace {

[[noreturn]] void fail(const std::string& field, const std::string& what) {
  throw std::invalid_argument(field + ": " + what);
}

}  // namespace

DecoderCore::DecoderCore(model::LoadedModel model, std::string model_id, std::string worker_id,
                         DecoderOptions options)
    : model_(std::move(model)),
      model_id_(std::move(model_id)),
      worker_id_(std::move(worker_id)),
      options_(options) {
  if (!model_.model) throw std::invalid_argument("DecoderCore: the loaded model has no network");
  const auto& extra = model_.extra;
  if (extra.is_object() && extra.contains("backbone_id"))
    backbone_id_ = extra.at("backbone_id").get<std::string>();
  const std::string tokenizer = extra.is_object() && extra.contains("tokenizer")
                                    ? extra.at("tokenizer").get<std::string>()
                                    : "wordpiece";
  codec_ =
      std::make_unique<text::SentenceCodec>(text::SentenceCodec::from_model(tokenizer, model_.vocabulary));
  if (extra.is_object() && extra.contains("relation_stats")) {
    model::RelationStats st;
    const auto& j = extra.at("relation_stats");
    const auto mean = j.at("mean").get<std::vector<float>>(), sd = j.at("std").get<std::vector<float>>();
    if (mean.size() != model::kRelationDim || sd.size() != model::kRelationDim)
      throw std::invalid_argument("model file: extra[\"relation_stats\"] must hold 15 means and 15 stds");
    std::copy(mean.begin(), mean.end(), st.mean.begin());
    std::copy(sd.begin(), sd.end(), st.std.begin());
    relation_stats_ = st;
  } else {
    log::warn("model ", model_id_,
              " has no relation statistics (extra[\"relation_stats\"]): x_rel is used raw");
  }
}

std::unique_ptr<DecoderCore> DecoderCore::from_file(const std::filesystem::path& path, std::string worker_id,
                                                    DecoderOptions options) {
  model::LoadedModel m = model::load_model(path);
  const std::string id = path.filename().string() + "@" + util::hex64(util::fnv1a64_of_file(path));
  return std::make_unique<DecoderCore>(std::move(m), id, std::move(worker_id), options);
}

void DecoderCore::check(const msg::EncodedFeatures& f) const {
  msg::validate(f);
  const auto& c = model_.config;
  if (f.target_feature.size() != c.target_dim)
    fail("EncodedFeatures.target_feature", std::to_string(f.target_feature.size()) +
                                               " values, the model expects " + std::to_string(c.target_dim));
  if (f.source_feature.size() != c.source_dim)
    fail("EncodedFeatures.source_feature", std::to_string(f.source_feature.size()) +
                                               " values, the model expects " + std::to_string(c.source_dim));
  if (f.scene.maps() != c.map_channels || f.scene.height != c.map_h || f.scene.width != c.map_w)
    fail("EncodedFeatures.scene", std::to_string(f.scene.maps()) + "x" + std::to_string(f.scene.height) +
                                      "x" + std::to_string(f.scene.width) + ", the model expects " +
                                      std::to_string(c.map_channels) + "x" + std::to_string(c.map_h) + "x" +
                                      std::to_string(c.map_w));
  if (options_.check_backbone && !backbone_id_.empty() && f.backbone_id != backbone_id_)
    fail("EncodedFeatures.backbone_id",
         "'" + f.backbone_id + "', but the model was trained on '" + backbone_id_ + "'");
}

msg::Instruction DecoderCore::process(const msg::EncodedFeatures& f) {
  auto r = process_batch({f});
  if (!r[0].output) throw std::invalid_argument(r[0].error);
  return std::move(*r[0].output);
}

std::vector<component::Processed<msg::Instruction>> DecoderCore::process_batch(
    const std::vector<msg::EncodedFeatures>& batch) {
  std::vector<component::Processed<msg::Instruction>> out(batch.size());
  std::vector<std::size_t> ok;
  for (std::size_t i = 0; i < batch.size(); ++i) {
    try {
      check(batch[i]);
      ok.push_back(i);
    } catch (const std::invalid_argument& e) {
      out[i].error = e.what();
    }
  }
  if (ok.empty()) return out;
  const auto& c = model_.config;
  const auto n = static_cast<nn::Index>(ok.size());
  const nn::Index px = c.map_h * c.map_w;
  model::AbenBatch<float> b;
  b.target.resize(c.target_dim, n);
  b.source.resize(c.source_dim, n);
  b.relation.resize(model::kRelationDim, n);
  b.scene.resize(c.map_channels, px * n);
  for (nn::Index k = 0; k < n; ++k) {
    const auto& f = batch[ok[static_cast<std::size_t>(k)]];
    b.target.col(k) = f.target_feature;
    b.source.col(k) = f.source_feature;
    model::RelationFeatures rel;
    for (int d = 0; d < model::kRelationDim; ++d) rel[static_cast<std::size_t>(d)] = f.x_rel[d];
    if (relation_stats_) rel = model::standardise(rel, *relation_stats_);
    for (int d = 0; d < model::kRelationDim; ++d) b.relation(d, k) = rel[static_cast<std::size_t>(d)];
    b.scene.middleCols(k * px, px) = f.scene.values;  // (C, h*w), column y*w + x: the nn layout
  }
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<model::Generation> gens = model_.model->generate(b, options_.decode);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() /
                    static_cast<double>(n);
  if (gens.size() != ok.size())
    throw std::logic_error("decoder: the model returned " + std::to_string(gens.size()) +
                           " generations for " + std::to_string(ok.size()) + " samples");
  for (std::size_t k = 0; k < ok.size(); ++k) {
    const auto& f = batch[ok[k]];
    const model::Generation& g = gens[k];
    msg::Instruction ins;
    ins.request_id = f.request_id;
    ins.run_id = f.run_id;
    ins.seq = f.seq;
    ins.text = codec_->decode(g.ids);
    ins.tokens = codec_->tokens(g.ids);
    if (g.ended) ins.tokens.emplace_back(text::kEosToken);
    ins.linguistic_attention = g.linguistic_attention.transpose();  // (steps, N)
    ins.visual_attention.height = static_cast<int>(g.map_h);
    ins.visual_attention.width = static_cast<int>(g.map_w);
    ins.visual_attention.values = g.visual_attention.transpose();  // (steps, map_h*map_w)
    ins.log_prob = static_cast<float>(g.log_prob);
    ins.model_id = model_id_;
    ins.worker_id = worker_id_;
    ins.encode_ms = f.encode_ms;
    ins.decode_ms = ms;
    ins.capture_time_ns = f.capture_time_ns;
    out[ok[k]].output = std::move(ins);
  }
  return out;
}

component::WorkerSummary run_decoder(const DecoderConfig& c) {
  component::Node node(msg::ComponentKind::kDecoder, c.common, c.handle_signals);
  auto core = DecoderCore::from_file(c.model, node.status().instance_id(), c.options);
  log::info("model ", core->model_id(), " (preset ", core->config().preset_name, ", vocabulary ",
            core->config().vocab_size, ", backbone ", core->backbone_id().empty() ? "?" : core->backbone_id(),
            "), beam width ", c.options.decode.beam_width);
  return component::run_worker<msg::EncodedFeatures, msg::Instruction>(
      node, c.worker, true,
      [&](const std::vector<msg::EncodedFeatures>& fs) { return core->process_batch(fs); });
}

}  // namespace aben::decoder
