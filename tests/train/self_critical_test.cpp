// Self-critical training: leave-one-out advantages, the referential reward, the weighted batch
// of drawn sentences, and self-critical epochs in a run (logged, resumable bit-exactly).
#include "aben/train/self_critical.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "aben/model/aben.hpp"
#include "aben/train/history.hpp"
#include "aben/train/trainer.hpp"
#include "train_fixture.hpp"

namespace aben::train {
namespace {

using testing::TinyWorld;

TEST(LeaveOneOutAdvantages, RewardMinusTheOtherDrawsMeanSummingToZeroPerTarget) {
  const std::vector<double> r = {1, 0, 0, 1, /* target 2: */ 1, 1, 1, 1, /* target 3: */ 0, 0, 1, 0};
  const auto a = leave_one_out_advantages(r, 4);
  ASSERT_EQ(a.size(), r.size());
  EXPECT_NEAR(a[0], 1.0 - 1.0 / 3, 1e-12);
  EXPECT_NEAR(a[1], 0.0 - 2.0 / 3, 1e-12);
  for (std::size_t i = 4; i < 8; ++i) EXPECT_EQ(a[i], 0.0) << "all draws pass: nothing to learn";
  EXPECT_NEAR(a[10], 1.0, 1e-12);
  EXPECT_NEAR(a[8], -1.0 / 3, 1e-12);
  for (std::size_t first = 0; first < r.size(); first += 4)
    EXPECT_NEAR(a[first] + a[first + 1] + a[first + 2] + a[first + 3], 0.0, 1e-12);
  EXPECT_THROW(leave_one_out_advantages(r, 5), std::invalid_argument);
  EXPECT_THROW(leave_one_out_advantages({1.0}, 1), std::invalid_argument);
}

TEST(StyleBonusAdvantages, LiftPassingDrawsAboveTheirTargetsMeanAndPushNoneDown) {
  // Target 1: three passes with styles 1, 2, 6 (mean 3) and a failure; target 2: one pass only.
  const std::vector<double> rewards = {1, 1, 1, 0, /* target 2: */ 1, 0, 0, 0};
  const std::vector<double> styles = {1, 2, 6, 9, /* target 2: */ 5, 0, 0, 0};
  const auto loo = leave_one_out_advantages(rewards, 4);
  const auto a = style_bonus_advantages(rewards, styles, 4, 0.1);
  ASSERT_EQ(a.size(), rewards.size());
  EXPECT_DOUBLE_EQ(a[0], loo[0]) << "below the mean: no bonus, and no penalty";
  EXPECT_DOUBLE_EQ(a[1], loo[1]);
  EXPECT_NEAR(a[2], loo[2] + 0.1 * (6 - 3), 1e-12);
  EXPECT_DOUBLE_EQ(a[3], loo[3]) << "a failure's style counts for nothing";
  for (std::size_t i = 4; i < 8; ++i)
    EXPECT_DOUBLE_EQ(a[i], loo[i]) << "one passing draw: nothing to compare";
  for (std::size_t i = 0; i < 8; ++i) EXPECT_GE(a[i] - loo[i], 0.0);
  EXPECT_THROW(style_bonus_advantages(rewards, {1.0}, 4, 0.1), std::invalid_argument);
}

TEST(ReferentialReward, EveryReferencePassesAVagueSentenceDoesNot) {
  TinyWorld w("sc_reward", 6);
  int checked = 0;
  for (std::size_t i = 0; i < w.ds.samples().size(); ++i) {
    for (const auto& ref : w.ds.samples()[i].references) {
      EXPECT_EQ(referential_reward(w.ds, i, ref), 1.0) << w.ds.samples()[i].id << ": " << ref;
      ++checked;
    }
    EXPECT_EQ(referential_reward(w.ds, i, "bring me the thing"), 0.0);
  }
  EXPECT_GT(checked, 10);
  EXPECT_THROW(referential_reward(w.ds, w.ds.samples().size(), "x"), std::out_of_range);
}

TEST(ReferentialReward, TheListenerPaysOneOverTheObjectsTheSentenceFits) {
  TinyWorld w("sc_listener", 6);
  int twins = 0;
  for (std::size_t i = 0; i < w.ds.samples().size(); ++i) {
    const auto& s = w.ds.samples()[i];
    const sim::SceneGraph& g = *w.ds.image_of(s).scene;
    const std::string kind = g.object(s.target_id).kind;
    int same_kind = 0;
    for (const auto& o : g.objects) same_kind += o.kind == kind ? 1 : 0;
    const std::string vague = "bring me the " + kind;  // fits every object of the target's kind
    EXPECT_DOUBLE_EQ(referential_reward(w.ds, i, vague, Reward::kListener), 1.0 / same_kind) << s.id;
    EXPECT_DOUBLE_EQ(referential_reward(w.ds, i, vague, Reward::kCheck), same_kind == 1 ? 1.0 : 0.0) << s.id;
    twins += same_kind > 1 ? 1 : 0;
    for (const auto& ref : s.references) EXPECT_EQ(referential_reward(w.ds, i, ref, Reward::kListener), 1.0);
    EXPECT_EQ(referential_reward(w.ds, i, "bring me the thing", Reward::kListener), 0.0);
  }
  EXPECT_GT(twins, 3) << "the tiny world should have targets with a same-kind twin";
  EXPECT_EQ(parse_reward("listener"), Reward::kListener);
  EXPECT_STREQ(reward_name(parse_reward("check")), "check");
  EXPECT_THROW(parse_reward("bleu"), std::invalid_argument);
}

TEST(WeighDraws, KeepsTheDrawsWithAnAdvantageWeightedByIt) {
  TinyWorld w("sc_weigh", 6);
  auto opt = w.options("run");
  opt.epochs = 1;
  const Trainer t(w.ds, w.features, opt);
  const auto samples = split_samples(w.ds, data::Split::kTrain);
  ASSERT_GE(samples.size(), 2u);
  // Two targets, three draws each: target A draws its own reference twice and a vague sentence;
  // target B draws only vague sentences (nothing to learn); one of A's references is cut.
  const std::size_t a = samples[0], b = samples[1];
  auto draw = [&](const std::string& text, bool ended) {
    model::Generation g;
    g.ids = t.codec().encode(text);
    g.ended = ended;
    return g;
  };
  const std::string ref = w.ds.samples()[a].references[0];
  const std::vector<std::size_t> sample_of = {a, a, a, b, b, b};
  const std::vector<model::Generation> draws = {draw(ref, true),        draw("bring me the thing", true),
                                                draw(ref, false),       draw("fetch it", true),
                                                draw("fetch it", true), draw("fetch it", true)};
  std::vector<double> rewards;
  for (std::size_t i = 0; i < draws.size(); ++i)
    rewards.push_back(draws[i].ended ? referential_reward(w.ds, sample_of[i], t.codec().decode(draws[i].ids))
                                     : 0.0);
  ASSERT_EQ(rewards, (std::vector<double>{1, 0, 0, 0, 0, 0})) << "the decoded reference must still pass";
  const BatchMaker batches(w.ds, w.features);
  const auto sc = weigh_draws(batches, sample_of, draws, rewards, 3, 2.0);
  EXPECT_EQ(sc.drawn, 6u);
  EXPECT_EQ(sc.passed, 0u) << "the caller counts the check's passes";
  EXPECT_DOUBLE_EQ(sc.reward_sum, 1.0);
  ASSERT_EQ(sc.batch.size(), 2);  // A's reference (+1) and A's vague sentence (-1/2); the cut one is left out
  EXPECT_EQ(sc.batch.tokens[0], draws[0].ids);
  EXPECT_EQ(sc.batch.tokens[1], draws[1].ids);
  EXPECT_FLOAT_EQ(sc.batch.weights[0], 2.0f * 1.0f);
  EXPECT_FLOAT_EQ(sc.batch.weights[1], 2.0f * -0.5f);
  const auto one = batches.samples(std::vector<std::size_t>{a});
  EXPECT_TRUE(sc.batch.target.col(1).isApprox(one.target.col(0)));
  EXPECT_THROW(weigh_draws(batches, sample_of, draws, {1.0}, 3, 1.0), std::invalid_argument);
}

TEST(ReferenceStyle, PaysTheReferencesWordingAndKnowsItsSamples) {
  TinyWorld w("sc_style", 6);
  const auto train = split_samples(w.ds, data::Split::kTrain);
  ASSERT_GT(train.size(), 3u);
  const ReferenceStyle style(w.ds, train);
  for (std::size_t s : train) {
    const auto& refs = w.ds.samples()[s].references;
    EXPECT_GT(style.score(s, refs.front()), style.score(s, "pick up it from there")) << w.ds.samples()[s].id;
    EXPECT_GE(style.score(s, "pick up it from there"), 0.0);
  }
  std::size_t outside = 0;
  while (std::find(train.begin(), train.end(), outside) != train.end()) ++outside;
  ASSERT_LT(outside, w.ds.samples().size());
  try {
    (void)style.score(outside, "bring me the cup");
    ADD_FAILURE() << "a sample outside the corpus must be refused";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(w.ds.samples()[outside].id), std::string::npos) << e.what();
  }
}

TEST(SelfCriticalBatch, DrawsScoresAndWeighsTheModelsOwnSentences) {
  TinyWorld w("sc_batch", 8);
  auto opt = w.options("run");
  opt.epochs = 3;
  Trainer t(w.ds, w.features, opt);
  t.run();  // a little training, so that some draws pass the check and some do not
  const auto samples = split_samples(w.ds, data::Split::kTrain);
  ASSERT_GT(samples.size(), 10u);
  const BatchMaker batches(w.ds, w.features);
  SelfCriticalOptions o;
  o.samples = 6;
  o.weight = 0.5;
  const auto sc = self_critical_batch(t.model(), batches, t.codec(), w.ds, samples, o, 17);
  EXPECT_EQ(sc.drawn, samples.size() * 6);
  EXPECT_LE(sc.passed, sc.drawn);
  const auto n = static_cast<std::size_t>(sc.batch.size());
  ASSERT_EQ(sc.batch.tokens.size(), n);
  ASSERT_EQ(sc.batch.weights.size(), n);
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_NE(sc.batch.weights[i], 0.0f);
    EXPECT_LE(std::abs(sc.batch.weights[i]), 0.5f + 1e-6f);  // |advantage| <= 1
  }
  // The same seed draws the same sentences; the batch trains like any other.
  const auto again = self_critical_batch(t.model(), batches, t.codec(), w.ds, samples, o, 17);
  EXPECT_EQ(again.batch.tokens, sc.batch.tokens);
  EXPECT_EQ(again.passed, sc.passed);
  if (n > 0) {
    nn::ParamStore<float> store(1);
    nn::Rng rng(2);
    model::TrainStepOptions inference;
    inference.training = false;
    const auto l = model::Aben<float>(t.config(), store).loss(sc.batch, inference, rng);
    EXPECT_TRUE(std::isfinite(l.total()));
  }
  // The style scales the rewards of passing draws; the draws and the check's passes stay.
  const ReferenceStyle style(w.ds, samples);
  o.style = &style;
  o.style_weight = 0.1;
  const auto styled = self_critical_batch(t.model(), batches, t.codec(), w.ds, samples, o, 17);
  EXPECT_EQ(styled.passed, sc.passed);
  EXPECT_EQ(styled.drawn, sc.drawn);
  EXPECT_GE(styled.reward_sum, sc.reward_sum);
  for (std::size_t s : samples) {
    const std::string& ref = w.ds.samples()[s].references.front();  // passes the check
    EXPECT_DOUBLE_EQ(draw_reward(w.ds, s, ref, o), 1.0 + 0.1 * style.score(s, ref)) << ref;
    EXPECT_GT(draw_reward(w.ds, s, ref, o), 1.0);
    EXPECT_EQ(draw_reward(w.ds, s, "bring me the thing", o), 0.0)
        << "a failure earns nothing, however worded";
  }
  o.style_bonus = true;  // the style goes to the advantages, not the reward
  EXPECT_EQ(draw_reward(w.ds, samples.front(), w.ds.samples()[samples.front()].references.front(), o), 1.0);
  o.style_bonus = false;
  o.style = nullptr;
  o.samples = 1;
  EXPECT_THROW(self_critical_batch(t.model(), batches, t.codec(), w.ds, samples, o, 17),
               std::invalid_argument);
}

TEST(Trainer, SelfCriticalEpochsRecordTheirRewardAndResumeBitExactly) {
  TinyWorld w("sc_run", 10);
  auto run_options = [&](const std::string& out) {  // 1 cross-entropy epoch, then 2 self-critical ones
    auto o = w.options(out);
    o.epochs = 3;
    o.self_critical_epochs = 2;
    o.self_critical_samples = 3;
    return o;
  };
  const auto opt = run_options("straight");
  Trainer straight(w.ds, w.features, opt);
  straight.run();
  ASSERT_EQ(straight.history().size(), 3u);
  EXPECT_EQ(straight.history()[0].train_reward, 0.0) << "epoch 1 is a cross-entropy epoch";
  for (std::size_t e = 1; e < 3; ++e) {
    EXPECT_GE(straight.history()[e].train_reward, 0.0);
    EXPECT_LE(straight.history()[e].train_reward, 1.0);
  }
  const auto rows = read_csv(opt.out_dir / "train_log.csv");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_NEAR(rows[2].train_reward, straight.history()[2].train_reward, 1e-9);

  {
    Trainer t(w.ds, w.features, run_options("split"));
    t.run_epoch();
    t.run_epoch();  // stop inside the self-critical phase
  }
  auto resumed = w.options("split");
  resumed.epochs = 0;  // the checkpoint's
  resumed.resume = resumed.out_dir / "last.ckpt";
  Trainer t2(w.ds, w.features, resumed);
  EXPECT_EQ(t2.options().self_critical_epochs, 2);
  EXPECT_EQ(t2.options().self_critical_samples, 3);
  EXPECT_EQ(t2.options().self_critical_cider, 0.0);
  t2.run();
  const auto& a = straight.store();
  const auto& b = t2.store();
  ASSERT_EQ(a.size(), b.size());
  for (nn::Index id = 0; id < static_cast<nn::Index>(a.entries().size()); ++id) {
    const auto va = a.value(id), vb = b.value(id);
    ASSERT_EQ(va.size(), vb.size());
    EXPECT_EQ(std::memcmp(va.data(), vb.data(), sizeof(float) * static_cast<std::size_t>(va.size())), 0)
        << a.entry(id).name << " differs after resume";
  }
  EXPECT_DOUBLE_EQ(t2.history()[2].train_reward, straight.history()[2].train_reward);

  auto too_many = w.options("bad");
  too_many.epochs = 2;
  too_many.self_critical_epochs = 3;
  EXPECT_THROW(Trainer(w.ds, w.features, too_many), std::invalid_argument);
}

TEST(Trainer, SelectByReferentialKeepsTheEpochWithTheBestCheckShareTiesByMeteor) {
  TinyWorld w("select", 10);
  auto opt = w.options("run");
  opt.epochs = 4;
  opt.select = "referential";
  opt.val_beam_width = 2;
  Trainer t(w.ds, w.features, opt);
  const auto s = t.run();
  std::size_t expect = 0;
  const auto& h = t.history();
  for (std::size_t e = 1; e < h.size(); ++e)
    if (h[e].val_referential > h[expect].val_referential ||
        (h[e].val_referential == h[expect].val_referential && h[e].val_meteor > h[expect].val_meteor))
      expect = e;
  EXPECT_EQ(s.best_epoch, h[expect].epoch);
  EXPECT_DOUBLE_EQ(s.best_referential, h[expect].val_referential);
  const auto best = model::load_model(opt.out_dir / "best.ckpt");
  EXPECT_EQ(best.extra.at("trainer").at("best_epoch").get<int>(), s.best_epoch);
  EXPECT_EQ(best.extra.at("trainer").at("options").at("select").get<std::string>(), "referential");

  auto bad = w.options("bad");
  bad.select = "bleu";
  EXPECT_THROW(Trainer(w.ds, w.features, bad), std::invalid_argument);
  bad.select = "";
  bad.val_beam_width = 0;
  EXPECT_THROW(Trainer(w.ds, w.features, bad), std::invalid_argument);
}

TEST(Trainer, AStyledSelfCriticalRunKeepsItsCiderWeightAndFloorsOnResume) {
  TinyWorld w("sc_styled", 8);
  auto o = w.options("styled");
  o.epochs = 2;
  o.self_critical_epochs = 1;
  o.self_critical_samples = 3;
  o.self_critical_cider = 0.5;
  o.select_min_meteor = 0.3;
  o.self_critical_style = "bonus";
  {
    Trainer t(w.ds, w.features, o);
    t.run_epoch();
  }
  auto resumed = w.options("styled");
  resumed.epochs = 0;
  resumed.resume = resumed.out_dir / "last.ckpt";
  Trainer t2(w.ds, w.features, resumed);
  EXPECT_EQ(t2.options().self_critical_cider, 0.5);
  EXPECT_EQ(t2.options().select_min_meteor, 0.3);
  EXPECT_EQ(t2.options().select_min_bleu4, 0.0);
  EXPECT_EQ(t2.options().self_critical_style, "bonus");
  t2.run();
  ASSERT_EQ(t2.history().size(), 2u);
  EXPECT_EQ(t2.checkpoint_extra().at("trainer").at("options").at("self_critical_cider").get<double>(), 0.5);
  auto unstyled = w.options("styled");
  unstyled.epochs = 0;
  unstyled.resume = resumed.resume;
  unstyled.self_critical_cider = 0.0;  // the command line overrides the checkpoint's
  EXPECT_EQ(Trainer(w.ds, w.features, unstyled).options().self_critical_cider, 0.0);
  auto bad = w.options("bad_style");
  bad.self_critical_style = "louder";
  EXPECT_THROW(Trainer(w.ds, w.features, bad), std::invalid_argument);
}

}  // namespace
}  // namespace aben::train
