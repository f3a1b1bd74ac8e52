#include "aben/nn/params.hpp"

#include <gtest/gtest.h>

namespace aben::nn {
namespace {

TEST(ParamStore, TensorsShareOneContiguousBufferWithGradientsBeside) {
  ParamStore<float> store(1);
  auto a = store.add("a", 3, 4, Init::constant(2.0));
  auto b = store.add("b", 5, 1, Init::uniform(0.5));
  auto run = store.add_buffer("running", 2, 1, Init::ones());
  EXPECT_EQ(a.value().data(), store.values());
  EXPECT_EQ(a.grad().data(), store.grads());
  EXPECT_GT(b.value().data(), a.value().data());
  EXPECT_LT(b.value().data() + 5, store.values() + store.size() + 1);
  EXPECT_EQ(store.trainable_count(), 17);
  EXPECT_EQ(a.value()(2, 3), 2.0f);
  EXPECT_TRUE((b.value().array().abs() <= 0.5f).all());
  EXPECT_FALSE(run.trainable());
  EXPECT_THROW(run.grad(), std::logic_error);
  EXPECT_EQ(run.value()(1, 0), 1.0f);
}

TEST(ParamStore, HandlesStayValidWhenLaterTensorsGrowTheBuffer) {
  ParamStore<double> store(1);
  auto a = store.add("a", 2, 2, Init::constant(3.0));
  for (int i = 0; i < 50; ++i) {
    std::string name = "t";  // appended: GCC 12 warns falsely on "t" + std::string (PR 105651)
    name += std::to_string(i);
    store.add(name, 100, 10, Init::zeros());
  }
  EXPECT_EQ(a.value()(1, 1), 3.0);
  EXPECT_EQ(store.find("a").value().data(), store.values());
}

TEST(ParamStore, ZeroGradClearsEveryGradient) {
  ParamStore<float> store(1);
  auto a = store.add("a", 3, 3, Init::zeros());
  auto b = store.add("b", 4, 2, Init::zeros());
  a.grad().setConstant(1.0f);
  b.grad().setConstant(2.0f);
  EXPECT_NEAR(store.grad_norm(), std::sqrt(9.0 + 8 * 4.0), 1e-6);
  store.zero_grad();
  EXPECT_EQ(store.grad_norm(), 0.0);
}

TEST(ParamStore, InitialisationIsDeterministicFromTheSeed) {
  ParamStore<float> s1(42), s2(42), s3(43);
  auto a1 = s1.add("w", 10, 10, Init::normal(1.0));
  auto a2 = s2.add("w", 10, 10, Init::normal(1.0));
  auto a3 = s3.add("w", 10, 10, Init::normal(1.0));
  EXPECT_EQ(a1.value(), a2.value());
  EXPECT_NE(a1.value(), a3.value());
  // Box-Muller normals: mean about 0, variance about 1.
  ParamStore<double> big(5);
  auto n = big.add("n", 10000, 1, Init::normal(1.0));
  const double mean = n.value().mean();
  const double var = (n.value().array() - mean).square().mean();
  EXPECT_NEAR(mean, 0.0, 0.05);
  EXPECT_NEAR(var, 1.0, 0.05);
}

TEST(ParamStore, RejectsDuplicateNamesAndUnknownLookups) {
  ParamStore<float> store(1);
  store.add("enc.weight", 2, 2, Init::zeros());
  try {
    store.add("enc.weight", 2, 2, Init::zeros());
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("enc.weight"), std::string::npos);
  }
  EXPECT_THROW(store.find("nope"), std::out_of_range);
  EXPECT_THROW(store.add("neg", -1, 2, Init::zeros()), std::invalid_argument);
}

TEST(Rng, SplitMix64MatchesItsReferenceSequence) {
  // Reference values of splitmix64 seeded with 0 (Vigna's splitmix64.c).
  Rng rng(0);
  EXPECT_EQ(rng.next_u64(), 0xe220a8397b1dcdafULL);
  EXPECT_EQ(rng.next_u64(), 0x6e789e6aa1b965f4ULL);
  EXPECT_EQ(rng.next_u64(), 0x06c45d188009454fULL);
}

}  // namespace
}  // namespace aben::nn
