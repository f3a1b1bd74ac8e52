#include "decoder/decoder.hpp"

#include <gtest/gtest.h>

#include "aben/dds/convert.hpp"
#include "aben/vision/native_backbone.hpp"
#include "capture/capture.hpp"
#include "encoder/encoder.hpp"
#include "fixtures.hpp"

namespace aben::decoder {
namespace {

std::vector<msg::EncodedFeatures> features(std::size_t n) {
  encoder::EncoderCore enc(vision::NativeBackbone::load(testing::tiny_model().backbone), "encoder#t");
  auto src = capture::make_dataset_source(testing::tiny_dataset(), "train", n);
  std::vector<msg::EncodedFeatures> out;
  while (auto it = src->next()) out.push_back(enc.process(capture::make_query(*it, "dec", out.size(), 77)));
  return out;
}

TEST(DecoderCore, DecodesWithAttentionShapedByStep) {
  auto core = DecoderCore::from_file(testing::tiny_model().model, "decoder#t");
  EXPECT_NE(core->model_id().find("model.ckpt@"), std::string::npos);
  const auto fs = features(3);
  for (const auto& f : fs) {
    const auto ins = core->process(f);
    msg::validate(ins);
    EXPECT_EQ(ins.request_id, f.request_id);
    EXPECT_EQ(ins.capture_time_ns, 77);
    EXPECT_EQ(ins.worker_id, "decoder#t");
    EXPECT_EQ(ins.model_id, core->model_id());
    const auto steps = static_cast<Eigen::Index>(ins.tokens.size());
    ASSERT_GT(steps, 0);
    EXPECT_LE(steps, core->config().max_length + 1);
    EXPECT_EQ(ins.linguistic_attention.rows(), steps);
    EXPECT_EQ(ins.linguistic_attention.cols(), core->config().context);
    EXPECT_EQ(ins.visual_attention.maps(), steps);
    EXPECT_EQ(ins.visual_attention.height * ins.visual_attention.width, ins.visual_attention.values.cols());
    // Attention weights are sigmoids.
    EXPECT_GE(ins.linguistic_attention.minCoeff(), 0.f);
    EXPECT_LE(ins.visual_attention.values.maxCoeff(), 1.f);
    // The text is the detokenised subwords (the final [SEP], when present, is not text).
    std::vector<int> ids;
    for (const auto& t : ins.tokens)
      if (t != "[SEP]") ids.push_back(core->codec().vocab().id(t));
    EXPECT_EQ(ins.text, core->codec().decode(ids));
    EXPECT_LE(ins.log_prob, 0.f);
  }
}

TEST(DecoderCore, ThePaperTableBaselinesGiveInstructionsTheReadersAccept) {
  const auto ds = data::load_dataset(testing::tiny_dataset());
  const auto dir = testing::temp_dir("decoder-baselines");
  const auto fs = features(2);
  for (const char* architecture : {"multi-abn", "vse"}) {
    SCOPED_TRACE(architecture);
    const auto path = testing::make_tiny_model(dir / (std::string(architecture) + ".ckpt"),
                                               testing::tiny_model().backbone, ds, 3, architecture);
    auto core = DecoderCore::from_file(path, "d");
    EXPECT_EQ(core->config().architecture, architecture);
    for (const auto& f : fs) {
      const auto ins = core->process(f);
      const auto steps = static_cast<Eigen::Index>(ins.tokens.size());
      ASSERT_GT(steps, 0);
      EXPECT_EQ(ins.linguistic_attention.size(), 0);  // no attention over the words
      EXPECT_EQ(ins.visual_attention.maps(), architecture == std::string("vse") ? 0 : steps);
      // What a reader of the topic does with it: validated on both sides of the wire.
      const msg::Instruction read = dds::from_msg(*dds::to_msg(ins));
      EXPECT_EQ(read.text, ins.text);
      EXPECT_EQ(read.visual_attention.values, ins.visual_attention.values);
    }
  }
}

TEST(DecoderCore, BatchesDecodeLikeSingleSamples) {
  auto core = DecoderCore::from_file(testing::tiny_model().model, "d");
  const auto fs = features(3);
  const auto batch = core->process_batch(fs);
  for (std::size_t i = 0; i < fs.size(); ++i) {
    ASSERT_TRUE(batch[i].output) << batch[i].error;
    EXPECT_EQ(batch[i].output->tokens, core->process(fs[i]).tokens);
  }
}

// A listener that keeps the least likely candidate (a huge negative log-prob weight): the
// published sentence is then the beam's last candidate, and a listener of other feature sizes
// is refused at start.
TEST(DecoderCore, AListenerReranksTheBeamsCandidates) {
  auto plain = DecoderCore::from_file(testing::tiny_model().model, "d");
  const auto& mc = plain->config();
  model::ListenerConfig lc = model::ListenerConfig::for_model(mc);
  lc.hash_dim = 32;
  lc.hidden = 4;
  lc.hidden2 = 3;
  lc.log_prob_weight = -1e6;
  DecoderOptions o;
  o.decode.beam_width = 4;
  o.listener = std::make_shared<model::Listener>(lc);
  auto reranked = DecoderCore::from_file(testing::tiny_model().model, "d", o);
  const auto fs = features(3);
  const auto batch = reranked->process_batch(fs);
  const auto model = model::load_model_bundle(testing::tiny_model().model);
  int changed = 0;
  for (std::size_t i = 0; i < fs.size(); ++i) {
    ASSERT_TRUE(batch[i].output) << batch[i].error;
    model::RelationFeatures rel;
    for (int d = 0; d < model::kRelationDim; ++d) rel[static_cast<std::size_t>(d)] = fs[i].x_rel[d];
    const std::vector<model::DecodeInput> input = {
        {fs[i].target_feature, fs[i].source_feature, fs[i].scene.values, rel}};
    const auto candidates = model.network().generate_candidates(model.decode_batch(input), o.decode);
    ASSERT_EQ(candidates.size(), 1u);
    const auto& least_likely = *std::min_element(
        candidates[0].begin(), candidates[0].end(),
        [](const model::Generation& a, const model::Generation& b) { return a.log_prob < b.log_prob; });
    EXPECT_EQ(batch[i].output->text, model.codec->decode(least_likely.ids));
    if (least_likely.ids != candidates[0].front().ids) ++changed;
  }
  EXPECT_GT(changed, 0) << "the beam gave no choice: the test checks nothing";
  lc.target_dim += 1;
  o.listener = std::make_shared<model::Listener>(lc);
  EXPECT_THROW(DecoderCore::from_file(testing::tiny_model().model, "d", o), std::invalid_argument);
}

TEST(DecoderCore, FeaturesThatDoNotFitTheModelAreRejectedNamingTheField) {
  auto core = DecoderCore::from_file(testing::tiny_model().model, "d");
  auto fs = features(3);
  fs[0].target_feature = Eigen::VectorXf::Ones(3);  // the wrong-size feature message
  fs[1].backbone_id = "other-cnn@0000000000000000";
  const auto r = core->process_batch(fs);
  ASSERT_FALSE(r[0].output);
  EXPECT_NE(r[0].error.find("EncodedFeatures.target_feature"), std::string::npos) << r[0].error;
  ASSERT_FALSE(r[1].output);
  EXPECT_NE(r[1].error.find("EncodedFeatures.backbone_id"), std::string::npos) << r[1].error;
  EXPECT_TRUE(r[2].output);  // the batch goes on

  DecoderOptions lax;
  lax.check_backbone = false;
  auto any = DecoderCore::from_file(testing::tiny_model().model, "d", lax);
  EXPECT_NO_THROW(any->process(fs[1]));
  auto scene = features(1)[0];
  scene.scene.values.conservativeResize(scene.scene.values.rows() - 1, Eigen::NoChange);
  EXPECT_THROW(any->process(scene), std::invalid_argument);
}

TEST(DecoderCore, RelationFeaturesAreStandardisedWithTheModelsStatistics) {
  // The raw x_rel through a model with statistics decodes exactly like x_rel standardised by
  // hand through the same model without them.
  auto with_stats = DecoderCore::from_file(testing::tiny_model().model, "d");
  auto m = model::load_model(testing::tiny_model().model);
  ASSERT_TRUE(m.extra.contains("relation_stats"));
  m.extra["relation_stats"] = {{"mean", std::vector<float>(15, 0.f)}, {"std", std::vector<float>(15, 1.f)}};
  DecoderCore without(model::make_model_bundle(std::move(m), "m", "identity statistics"), "d");
  const auto ds = data::load_dataset(testing::tiny_dataset());
  for (auto f : features(2)) {
    const auto a = with_stats->process(f);
    model::RelationFeatures rel;
    for (int d = 0; d < 15; ++d) rel[static_cast<std::size_t>(d)] = f.x_rel[d];
    rel = model::standardise(rel, ds.relation_stats());
    for (int d = 0; d < 15; ++d) f.x_rel[d] = rel[static_cast<std::size_t>(d)];
    const auto b = without.process(f);
    EXPECT_EQ(a.tokens, b.tokens);
    EXPECT_EQ(a.log_prob, b.log_prob);
    EXPECT_EQ(a.linguistic_attention, b.linguistic_attention);
  }
}

TEST(DecoderCore, AModelFileWithoutItsRecordIsRefusedNamingTheKey) {
  for (const char* key : {"tokenizer", "backbone_id", "relation_stats"}) {
    auto m = model::load_model(testing::tiny_model().model);
    m.extra.erase(key);
    try {
      model::make_model_bundle(std::move(m), "m", "model file x.ckpt");
      FAIL() << "a model without extra[\"" << key << "\"] was accepted";
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("x.ckpt"), std::string::npos) << what;
      EXPECT_NE(what.find(key), std::string::npos) << what;
    }
  }
  auto m = model::load_model(testing::tiny_model().model);
  m.extra["relation_stats"]["std"][3] = 0.0;
  EXPECT_THROW(model::make_model_bundle(std::move(m), "m", "x"), std::invalid_argument);
}

}  // namespace
}  // namespace aben::decoder
