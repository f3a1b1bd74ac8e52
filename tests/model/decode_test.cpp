// Decoding: greedy vs beam search, max-length cut, forced EOS, batching, log-probabilities
// consistent with the training forward pass, attention outputs.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "aben/model/aben.hpp"
#include "aben/nn/adam.hpp"
#include "test_util.hpp"

namespace aben::model {
namespace {

using testing::random_batch;
using testing::tiny_config;

void expect_same(const Generation& a, const Generation& b) {
  EXPECT_EQ(a.ids, b.ids);
  EXPECT_EQ(a.ended, b.ended);
  EXPECT_NEAR(a.log_prob, b.log_prob, 1e-9);
  EXPECT_TRUE(a.linguistic_attention.isApprox(b.linguistic_attention));
  EXPECT_TRUE(a.visual_attention.isApprox(b.visual_attention));
}

// A model whose generation branch strongly prefers one token over the others (by its bias).
void bias_token(nn::ParamStore<double>& store, int token, double value) {
  store.find("aben.gen.out.bias").value()(token, 0) = value;
}

// The single-sample batch of column i of `batch`, with the given tokens.
AbenBatch<double> column(const AbenConfig& c, const AbenBatch<double>& batch, nn::Index i,
                         std::vector<int> ids) {
  auto one = random_batch<double>(c, {std::move(ids)}, 1);
  one.target = batch.target.col(i);
  one.source = batch.source.col(i);
  one.relation = batch.relation.col(i);
  one.scene = batch.scene.middleCols(i * c.map_h * c.map_w, c.map_h * c.map_w);
  return one;
}

// A tiny double model (parameters drawn from `store_seed`) whose EOS bias is `eos_bias`, and a
// random batch of `samples` feature columns without tokens (drawn from `batch_seed`).
struct BiasedModel {
  BiasedModel(std::uint64_t store_seed, double eos_bias, std::uint64_t batch_seed, nn::Index samples,
              const AbenConfig& config = tiny_config())
      : c(config), store(store_seed), model(c, store) {
    bias_token(store, c.eos_id, eos_bias);
    batch = random_batch<double>(c, {}, batch_seed, samples);
  }

  // Expects the generation `g` of column i to score as the teacher-forced generation loss of its
  // own tokens: log_prob is the model's log P_g of the sequence.
  void expect_teacher_forced_log_prob(nn::Index i, const Generation& g) {
    const Losses l = model.evaluate(column(c, batch, i, g.ids));
    EXPECT_NEAR(-l.generation * static_cast<double>(l.tokens), g.log_prob, 1e-9);
  }

  const AbenConfig c;
  nn::ParamStore<double> store;
  Aben<double> model;
  AbenBatch<double> batch;
};

TEST(Decode, BeamWidthOneEqualsGreedy) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    BiasedModel m(seed, 1.5, seed + 10, 4);  // some samples end early, some not
    const auto greedy = m.model.generate(m.batch, {});
    DecodeOptions beam1;
    beam1.force_beam = true;
    const auto beam = m.model.generate(m.batch, beam1);
    ASSERT_EQ(greedy.size(), 4u);
    ASSERT_EQ(beam.size(), 4u);
    for (std::size_t i = 0; i < greedy.size(); ++i) expect_same(greedy[i], beam[i]);
  }
}

// Without pooling the VAB map is 4x4: its 16 pixels fall into 9 classes of inside taps, and
// decoding streams one first-convolution matrix per class. The log-probabilities are still the
// teacher-forced pass's, which uses one per pixel.
TEST(Decode, UnpooledMapScoresLikeTheTeacherForcedPass) {
  AbenConfig c = tiny_config();
  c.vab_avg_pool = false;
  for (std::uint64_t seed : {1u, 2u}) {
    BiasedModel m(seed, 1.5, seed + 20, 3, c);
    const auto greedy = m.model.generate(m.batch, {});
    ASSERT_EQ(greedy.size(), 3u);
    for (std::size_t i = 0; i < greedy.size(); ++i)
      if (greedy[i].ended) m.expect_teacher_forced_log_prob(static_cast<nn::Index>(i), greedy[i]);
  }
}

TEST(Decode, BatchedEqualsOneByOne) {
  BiasedModel m(4, 1.0, 5, 3);
  for (int width : {1, 3}) {
    DecodeOptions o;
    o.beam_width = width;
    const auto all = m.model.generate(m.batch, o);
    for (nn::Index i = 0; i < 3; ++i) {
      const auto single = m.model.generate(column(m.c, m.batch, i, {}), o);
      ASSERT_EQ(single.size(), 1u);
      expect_same(all[static_cast<std::size_t>(i)], single[0]);
    }
  }
}

TEST(Decode, NeverEndingModelIsCutAtMaxLength) {
  BiasedModel m(5, -1e6, 6, 2);
  for (int width : {1, 4}) {
    for (nn::Index max_len : {nn::Index(0), nn::Index(3)}) {
      DecodeOptions o;
      o.beam_width = width;
      o.max_length = max_len;
      const auto out = m.model.generate(m.batch, o);
      const nn::Index expect_len = max_len > 0 ? max_len : m.c.max_length;
      ASSERT_EQ(out.size(), 2u);
      for (const auto& g : out) {
        EXPECT_FALSE(g.ended);
        EXPECT_EQ(static_cast<nn::Index>(g.ids.size()), expect_len);
        EXPECT_EQ(g.linguistic_attention.cols(), expect_len);
        EXPECT_EQ(g.visual_attention.cols(), expect_len);
        for (int id : g.ids) {
          EXPECT_NE(id, m.c.pad_id);
          EXPECT_NE(id, m.c.bos_id);
          EXPECT_NE(id, m.c.eos_id);
        }
      }
    }
  }
}

TEST(Decode, ForcedEosGivesAnEmptyEndedSentence) {
  BiasedModel m(6, 1e3, 7, 2);
  for (int width : {1, 3}) {
    DecodeOptions o;
    o.beam_width = width;
    for (const auto& g : m.model.generate(m.batch, o)) {
      EXPECT_TRUE(g.ended);
      EXPECT_TRUE(g.ids.empty());
      EXPECT_EQ(g.linguistic_attention.cols(), 1);
      EXPECT_NEAR(g.log_prob, 0.0, 1e-9);
    }
  }
}

TEST(Decode, LogProbMatchesTheTeacherForcedGenerationLoss) {
  BiasedModel m(7, 2.0, 8, 3);
  for (int width : {1, 3}) {
    DecodeOptions o;
    o.beam_width = width;
    o.length_alpha = width == 3 ? 0.7 : 0.0;
    const auto out = m.model.generate(m.batch, o);
    int ended = 0;
    for (nn::Index i = 0; i < 3; ++i) {
      const auto& g = out[static_cast<std::size_t>(i)];
      if (!g.ended) continue;
      ++ended;
      m.expect_teacher_forced_log_prob(i, g);
    }
    EXPECT_GT(ended, 0);
  }
}

TEST(Decode, SamplingIsRepeatableVariedAndScoredByTheModel) {
  BiasedModel m(12, 1.0, 13, 3);
  DecodeOptions o;
  o.sample = true;
  o.seed = 99;
  const auto a = m.model.generate(m.batch, o);
  const auto b = m.model.generate(m.batch, o);
  ASSERT_EQ(a.size(), 3u);
  for (std::size_t i = 0; i < a.size(); ++i) expect_same(a[i], b[i]);
  std::set<std::vector<int>> seen;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    o.seed = seed;
    const auto g = m.model.generate(m.batch, o);
    seen.insert(g[0].ids);
    for (nn::Index i = 0; i < 3; ++i) {
      const auto& gi = g[static_cast<std::size_t>(i)];
      for (int id : gi.ids) {
        EXPECT_NE(id, m.c.pad_id);
        EXPECT_NE(id, m.c.bos_id);
      }
      if (!gi.ended) continue;
      m.expect_teacher_forced_log_prob(i, gi);  // also for a drawn sequence
    }
  }
  EXPECT_GE(seen.size(), 5u) << "an untrained model's samples should differ from seed to seed";
  // A temperature near 0 sharpens the distribution to its argmax: greedy decoding.
  o.temperature = 1e-4;
  const auto cold = m.model.generate(m.batch, o);
  const auto greedy = m.model.generate(m.batch, {});
  for (std::size_t i = 0; i < cold.size(); ++i) expect_same(cold[i], greedy[i]);
}

TEST(Decode, WiderBeamFindsAtLeastAsLikelyASentenceHere) {
  // Not a theorem for beam search in general, but it holds on this seed, where greedy's choices
  // are often not the likeliest sentence (beam 5 beats it on 4 of 8 samples): it guards against
  // a beam that ignores its width. Seeds where EOS dominates end both at once and prove nothing.
  BiasedModel m(7, 0.5, 8, 8);
  const auto greedy = m.model.generate(m.batch, {});
  DecodeOptions o;
  o.beam_width = 5;
  const auto beam = m.model.generate(m.batch, o);
  int compared = 0, better = 0;
  for (std::size_t i = 0; i < greedy.size(); ++i) {
    if (greedy[i].ended && beam[i].ended) {
      ++compared;
      EXPECT_GE(beam[i].log_prob, greedy[i].log_prob - 1e-12);
      better += beam[i].log_prob > greedy[i].log_prob + 1e-12;
    }
  }
  ASSERT_GT(compared, 0) << "no sample ended under both decodings: the check compared nothing";
  EXPECT_GT(better, 0) << "the width-5 beam never found a likelier sentence than greedy";
}

TEST(Decode, AttentionOutputsHaveTheDocumentedShapes) {
  const AbenConfig c = tiny_config();
  nn::ParamStore<float> store(9);
  Aben<float> model(c, store);
  const auto batch = random_batch<float>(c, {}, 10, 2);
  for (const auto& g : model.generate(batch, {})) {
    const nn::Index steps = static_cast<nn::Index>(g.ids.size()) + (g.ended ? 1 : 0);
    EXPECT_EQ(g.map_h, c.vab_map_h());
    EXPECT_EQ(g.map_w, c.vab_map_w());
    EXPECT_EQ(g.linguistic_attention.rows(), c.context);
    EXPECT_EQ(g.linguistic_attention.cols(), steps);
    EXPECT_EQ(g.visual_attention.rows(), g.map_h * g.map_w);
    EXPECT_EQ(g.visual_attention.cols(), steps);
    EXPECT_GT(g.visual_attention.minCoeff(), 0.0f);
    EXPECT_LT(g.visual_attention.maxCoeff(), 1.0f);
    EXPECT_GT(g.linguistic_attention.minCoeff(), 0.0f);
    EXPECT_LT(g.linguistic_attention.maxCoeff(), 1.0f);
  }
}

TEST(Decode, Bf16WeightsDecodeCloseToFp32AndFollowTraining) {
  for (const char* architecture : {"aben", "multi-abn"}) {
    SCOPED_TRACE(architecture);
    AbenConfig c = tiny_config();
    c.architecture = architecture;
    c.hidden = 24;
    c.embed = 16;
    c.gen_hidden = 20;
    nn::ParamStore<float> store(21);
    Aben<float> model(c, store);
    const auto batch = random_batch<float>(c, {{5, 6, 7}, {8}, {9, 10}, {4, 5}}, 11);
    DecodeOptions beam;
    beam.beam_width = 3;
    const auto fp32 = model.generate(batch, beam);
    model.set_decode_precision(DecodePrecision::kBf16);
    EXPECT_EQ(model.decode_precision(), DecodePrecision::kBf16);
    const auto bf16 = model.generate(batch, beam);
    int same = 0;
    for (std::size_t i = 0; i < fp32.size(); ++i) {
      if (fp32[i].ids != bf16[i].ids) continue;
      ++same;
      EXPECT_NE(fp32[i].log_prob, bf16[i].log_prob) << "the bf16 copies were not used";
      EXPECT_NEAR(fp32[i].log_prob, bf16[i].log_prob, 0.02 * std::abs(fp32[i].log_prob) + 1e-3);
    }
    EXPECT_GT(same, 0);
    // A training step changes the weights: the next decode packs them again, as a fresh call would.
    nn::Adam<float> adam(store);
    nn::Rng rng(3);
    store.zero_grad();
    model.forward_backward(batch, {}, rng);
    adam.step();
    const auto after = model.generate(batch, beam);
    model.set_decode_precision(DecodePrecision::kBf16);
    const auto repacked = model.generate(batch, beam);
    for (std::size_t i = 0; i < after.size(); ++i) {
      EXPECT_EQ(after[i].ids, repacked[i].ids);
      EXPECT_EQ(after[i].log_prob, repacked[i].log_prob);
    }
    model.set_decode_precision(DecodePrecision::kFp32);
    const auto back = model.generate(batch, beam);
    EXPECT_NE(back[0].log_prob, after[0].log_prob);
  }
  EXPECT_EQ(parse_decode_precision("bf16"), DecodePrecision::kBf16);
  EXPECT_STREQ(decode_precision_name(DecodePrecision::kFp32), "fp32");
  EXPECT_THROW(parse_decode_precision("int4"), std::invalid_argument);
  nn::ParamStore<double> dstore(1);
  Aben<double> dmodel(tiny_config(), dstore);
  EXPECT_THROW(dmodel.set_decode_precision(DecodePrecision::kBf16), std::invalid_argument);
}

TEST(Decode, EmptyBatchAndBadOptions) {
  const AbenConfig c = tiny_config();
  nn::ParamStore<float> store(9);
  Aben<float> model(c, store);
  const auto empty = random_batch<float>(c, {}, 1, 0);
  DecodeOptions o;
  o.beam_width = 3;
  EXPECT_TRUE(model.generate(empty, o).empty());
  const auto batch = random_batch<float>(c, {}, 1, 1);
  o.beam_width = 0;
  EXPECT_THROW(model.generate(batch, o), std::invalid_argument);
  o.beam_width = 1;
  o.max_length = -2;
  EXPECT_THROW(model.generate(batch, o), std::invalid_argument);
  o.max_length = 0;
  o.sample = true;
  o.temperature = 0.0;
  EXPECT_THROW(model.generate(batch, o), std::invalid_argument);
  o.temperature = 1.0;
  o.beam_width = 2;
  EXPECT_THROW(model.generate(batch, o), std::invalid_argument);
}

}  // namespace
}  // namespace aben::model
