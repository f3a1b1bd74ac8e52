#include "decoder/decoder.hpp"

#include <chrono>

#include "aben/text/special_tokens.hpp"
#include "aben/util/log.hpp"

namespace aben::decoder {
namespace {

[[noreturn]] void fail(const std::string& field, const std::string& what) {
  throw std::invalid_argument(field + ": " + what);
}

}  // namespace

DecoderCore::DecoderCore(model::ModelBundle model, std::string worker_id, DecoderOptions options)
    : model_(std::move(model)), worker_id_(std::move(worker_id)), options_(std::move(options)) {
  model_.network().set_decode_precision(options_.precision);
  if (const auto& l = options_.listener) {
    const auto& c = model_.config();
    const auto& lc = l->config();
    if (!lc.reads_features_of(c))
      throw std::invalid_argument(
          "--listener: it reads features of " + std::to_string(lc.target_dim) + "/" +
          std::to_string(lc.source_dim) + " values and a " + std::to_string(lc.map_channels) + "x" +
          std::to_string(lc.map_h) + "x" + std::to_string(lc.map_w) + " map, the model " +
          std::to_string(c.target_dim) + "/" + std::to_string(c.source_dim) + " and " +
          std::to_string(c.map_channels) + "x" + std::to_string(c.map_h) + "x" + std::to_string(c.map_w));
  }
}

std::unique_ptr<DecoderCore> DecoderCore::from_file(const std::filesystem::path& path, std::string worker_id,
                                                    DecoderOptions options) {
  return std::make_unique<DecoderCore>(model::load_model_bundle(path), std::move(worker_id), options);
}

void DecoderCore::check(const msg::EncodedFeatures& f) const {
  msg::validate(f);
  const auto& c = model_.config();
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
  if (options_.check_backbone && f.backbone_id != backbone_id())
    fail("EncodedFeatures.backbone_id",
         "'" + f.backbone_id + "', but the model was trained on '" + backbone_id() + "'");
}

msg::Instruction DecoderCore::process(const msg::EncodedFeatures& f) {
  auto r = process_batch({f});
  if (!r[0].output) throw std::invalid_argument(r[0].error);
  return std::move(*r[0].output);
}

std::size_t DecoderCore::pick_by_listener(const model::DecodeInput& input,
                                          const std::vector<model::Generation>& candidates) const {
  std::vector<model::ListenerInput> judged;
  std::vector<double> log_probs;
  for (const auto& g : candidates) {
    judged.push_back({input.target, input.source, input.scene, input.raw_relation, codec().decode(g.ids)});
    log_probs.push_back(g.log_prob);
  }
  const auto& l = *options_.listener;
  return model::pick_candidate(l.logits(judged), log_probs, l.config().log_prob_weight);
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
  const auto n = static_cast<nn::Index>(ok.size());
  std::vector<model::DecodeInput> inputs;
  inputs.reserve(ok.size());
  for (std::size_t k : ok) {
    const auto& f = batch[k];
    model::RelationFeatures rel;
    for (int d = 0; d < model::kRelationDim; ++d) rel[static_cast<std::size_t>(d)] = f.x_rel[d];
    inputs.push_back(
        {f.target_feature, f.source_feature, f.scene.values, rel});  // scene: (C, h*w), the nn layout
  }
  const model::AbenBatch<float> b = model_.decode_batch(inputs);
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<model::Generation> gens;
  if (options_.listener) {
    auto candidates = model_.network().generate_candidates(b, options_.decode);
    for (std::size_t k = 0; k < candidates.size(); ++k)
      gens.push_back(std::move(candidates[k][pick_by_listener(inputs[k], candidates[k])]));
  } else {
    gens = model_.network().generate(b, options_.decode);
  }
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
    ins.text = codec().decode(g.ids);
    ins.tokens = codec().tokens(g.ids);
    if (g.ended) ins.tokens.emplace_back(text::kEosToken);
    ins.linguistic_attention = g.linguistic_attention.transpose();  // (steps, N)
    if (g.visual_attention.size() > 0) {  // a vse model (paper-table baseline) has no visual attention
      ins.visual_attention.height = static_cast<int>(g.map_h);
      ins.visual_attention.width = static_cast<int>(g.map_w);
      ins.visual_attention.values = g.visual_attention.transpose();  // (steps, map_h*map_w)
    }
    ins.log_prob = static_cast<float>(g.log_prob);
    ins.model_id = model_.id;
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
  DecoderOptions options = c.options;
  if (!c.listener.empty()) options.listener = model::Listener::load(c.listener);
  auto core = DecoderCore::from_file(c.model, node.status().instance_id(), options);
  log::info("model ", core->model_id(), " (preset ", core->config().preset_name, ", vocabulary ",
            core->config().vocab_size, ", backbone ", core->backbone_id(), "), beam width ",
            c.options.decode.beam_width, options.listener ? ", reranked by " + c.listener.string() : "");
  return component::run_worker<msg::EncodedFeatures, msg::Instruction>(
      node, c.worker, [&](const std::vector<msg::EncodedFeatures>& fs) { return core->process_batch(fs); });
}

}  // namespace aben::decoder
