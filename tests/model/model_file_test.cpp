// Model files: save/load round trip (identical outputs), optimiser state, clear errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "aben/model/aben.hpp"
#include "aben/nn/adam.hpp"
#include "aben/nn/checkpoint.hpp"
#include "test_util.hpp"

namespace aben::model {
namespace {

using testing::random_batch;
using testing::tiny_config;

class ModelFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("aben_model_file_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::vector<std::string> vocab(const AbenConfig& c) {
    std::vector<std::string> v;
    for (nn::Index i = 0; i < c.vocab_size; ++i) v.push_back("tok" + std::to_string(i));
    return v;
  }
  std::string error_of(const std::filesystem::path& p) {
    try {
      load_model(p);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "(no exception)";
  }
  std::filesystem::path dir_;
};

TEST_F(ModelFile, RoundTripGivesIdenticalOutputs) {
  const AbenConfig c = tiny_config();
  nn::ParamStore<float> store(3);
  Aben<float> model(c, store);
  const auto batch = random_batch<float>(c, {{5, 6, 7}, {8}}, 4);
  nn::Adam<float> adam(store);
  nn::Rng rng(1);
  for (int i = 0; i < 3; ++i) {  // train a little so running statistics and weights move
    store.zero_grad();
    model.forward_backward(batch, {}, rng);
    adam.step();
  }
  const nlohmann::json extra = {{"backbone", "native-v1"}, {"epoch", 3}};
  const auto path = dir_ / "m.aben";
  save_model(path, c, vocab(c), store, extra);
  const LoadedModel m = load_model(path);
  EXPECT_EQ(m.config.to_json(), c.to_json());
  EXPECT_EQ(m.vocabulary, vocab(c));
  EXPECT_EQ(m.extra, extra);
  EXPECT_FALSE(m.has_optimizer_state);
  EXPECT_EQ(model.evaluate(batch).total(), m.model->evaluate(batch).total());
  DecodeOptions o;
  o.beam_width = 2;
  const auto a = model.generate(batch, o), b = m.model->generate(batch, o);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].ids, b[i].ids);
    EXPECT_EQ(a[i].log_prob, b[i].log_prob);
    EXPECT_EQ(a[i].visual_attention, b[i].visual_attention);
  }
  // Bit-exact tensors, buffers included.
  ASSERT_EQ(m.store->size(), store.size());
  EXPECT_TRUE(std::equal(store.values(), store.values() + store.size(), m.store->values()));
}

TEST_F(ModelFile, OptimiserStateResumesBitExactly) {
  const AbenConfig c = tiny_config();
  const auto batch = random_batch<float>(c, {{5, 6, 7}, {8, 9}}, 4);
  auto train = [&](nn::ParamStore<float>& store, Aben<float>& model, nn::Adam<float>& adam, int steps) {
    nn::Rng rng(9);
    for (int i = 0; i < steps; ++i) {
      store.zero_grad();
      model.forward_backward(batch, {}, rng);
      adam.step();
    }
  };
  nn::ParamStore<float> s1(3);
  Aben<float> m1(c, s1);
  nn::Adam<float> a1(s1);
  train(s1, m1, a1, 2);
  const auto path = dir_ / "resume.aben";
  save_model(path, c, vocab(c), s1, {}, &a1);
  train(s1, m1, a1, 2);

  LoadedModel l = load_model(path);
  ASSERT_TRUE(l.has_optimizer_state);
  EXPECT_EQ(l.adam_steps, 2);
  nn::Adam<float> a2(*l.store);
  a2.set_steps(l.adam_steps);
  train(*l.store, *l.model, a2, 2);
  EXPECT_TRUE(std::equal(s1.values(), s1.values() + s1.size(), l.store->values()));
}

TEST_F(ModelFile, CorruptedOrForeignFilesGiveClearErrors) {
  const AbenConfig c = tiny_config();
  nn::ParamStore<float> store(3);
  Aben<float> model(c, store);
  const auto path = dir_ / "good.aben";
  save_model(path, c, vocab(c), store);
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto write = [&](const std::string& name, const std::string& data) {
    const auto p = dir_ / name;
    std::ofstream(p, std::ios::binary) << data;
    return p;
  };
  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x5a;
  const std::string e1 = error_of(write("flipped.aben", flipped));
  EXPECT_NE(e1.find("flipped.aben"), std::string::npos) << e1;
  EXPECT_NE(e1.find("checksum"), std::string::npos) << e1;
  const std::string e2 = error_of(write("truncated.aben", bytes.substr(0, bytes.size() - 7)));
  EXPECT_NE(e2.find("truncated.aben"), std::string::npos) << e2;
  const std::string e3 = error_of(dir_ / "missing.aben");
  EXPECT_NE(e3.find("missing.aben"), std::string::npos) << e3;
  EXPECT_NE(error_of(write("empty.aben", "")).find("empty.aben"), std::string::npos);

  // A valid checkpoint that is not an aben model, and one with a bad configuration.
  nn::Checkpoint other = nn::checkpoint_from_store(store, "{\"hello\": 1}", vocab(c));
  nn::write_checkpoint((dir_ / "foreign.aben").string(), other);
  EXPECT_NE(error_of(dir_ / "foreign.aben").find("not an aben model"), std::string::npos);
  nlohmann::json cfg = c.to_json();
  cfg.erase("hidden");
  nn::Checkpoint bad = nn::checkpoint_from_store(
      store, nlohmann::json{{"format", "aben-model"}, {"version", 1}, {"config", cfg}}.dump(), vocab(c));
  nn::write_checkpoint((dir_ / "badcfg.aben").string(), bad);
  const std::string e4 = error_of(dir_ / "badcfg.aben");
  EXPECT_NE(e4.find("\"hidden\" is missing"), std::string::npos) << e4;
  nn::Checkpoint future = nn::checkpoint_from_store(
      store, nlohmann::json{{"format", "aben-model"}, {"version", 99}, {"config", c.to_json()}}.dump(),
      vocab(c));
  nn::write_checkpoint((dir_ / "future.aben").string(), future);
  EXPECT_NE(error_of(dir_ / "future.aben").find("version 99"), std::string::npos);
  // Config and tensors disagree (a tensor of another shape).
  AbenConfig bigger = c;
  bigger.hidden = c.hidden + 1;
  nn::Checkpoint mismatch = nn::checkpoint_from_store(
      store, nlohmann::json{{"format", "aben-model"}, {"version", 1}, {"config", bigger.to_json()}}.dump(),
      vocab(c));
  nn::write_checkpoint((dir_ / "mismatch.aben").string(), mismatch);
  EXPECT_NE(error_of(dir_ / "mismatch.aben").find("shape"), std::string::npos);
}

TEST_F(ModelFile, SaveChecksTheVocabulary) {
  const AbenConfig c = tiny_config();
  nn::ParamStore<float> store(3);
  Aben<float> model(c, store);
  EXPECT_THROW(save_model(dir_ / "x.aben", c, {"a", "b"}, store), std::invalid_argument);
}

}  // namespace
}  // namespace aben::model
