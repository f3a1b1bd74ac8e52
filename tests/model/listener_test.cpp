#include "aben/model/listener.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "aben/nn/checkpoint.hpp"
#include "aben/nn/rng.hpp"
#include "test_util.hpp"

namespace aben::model {
namespace {

ListenerConfig tiny_config() {
  ListenerConfig c;
  c.target_dim = 3;
  c.source_dim = 2;
  c.map_channels = 2;
  c.map_h = 3;
  c.map_w = 4;
  c.hash_dim = 16;
  c.hidden = 5;
  c.hidden2 = 4;
  return c;
}

using testing::target_box;

TEST(ListenerHashes, AreCaseInsensitiveSortedUniqueAndReadWordOrder) {
  const auto a = sentence_hashes("Bring me the RED cup", 4096);
  EXPECT_EQ(a, sentence_hashes("bring me the red cup", 4096));
  EXPECT_TRUE(std::is_sorted(a.begin(), a.end()));
  EXPECT_EQ(std::adjacent_find(a.begin(), a.end()), a.end());
  EXPECT_EQ(a.size(), 9u);  // 5 words + 4 bigrams, no collision at 4096 buckets
  // The same words in another order: the bigrams tell "the cup left of the apple" from its mirror.
  EXPECT_NE(sentence_hashes("the cup left of the apple", 4096),
            sentence_hashes("the apple left of the cup", 4096));
  EXPECT_TRUE(sentence_hashes("", 16).empty());
  EXPECT_THROW(sentence_hashes("a", 0), std::invalid_argument);
}

TEST(Listener, ScenePartTakesTheCellsAroundTheTarget) {
  const Listener listener(tiny_config());
  Eigen::VectorXf target(3), source(2);
  target << 1, 2, 3;
  source << 4, 5;
  Eigen::MatrixXf scene(2, 12);  // cell p = y * 4 + x holds (p, -p)
  for (int p = 0; p < 12; ++p) scene.col(p) << static_cast<float>(p), static_cast<float>(-p);
  // Centre at (0.3, 0.5) of the image: cell x 1, y 1 = cell 5.
  const auto part = listener.scene_part({target, source, scene, target_box(0.2f, 0.4f, 0.2f, 0.2f), ""});
  ASSERT_EQ(part.size(), tiny_config().scene_dim());
  EXPECT_EQ(part.head(3), target);
  EXPECT_EQ(part.segment(3, 2), source);
  const int maps = 3 + 2 + kRelationDim;
  EXPECT_FLOAT_EQ(part(maps), 5.5f);                 // the mean over the cells
  const std::vector<float> cells = {5, 4, 6, 1, 9};  // centre, left, right, above, below
  for (std::size_t k = 0; k < cells.size(); ++k) {
    EXPECT_FLOAT_EQ(part(maps + 2 * static_cast<int>(k + 1)), cells[k]) << "cell " << k;
    EXPECT_FLOAT_EQ(part(maps + 2 * static_cast<int>(k + 1) + 1), -cells[k]) << "cell " << k;
  }
  // At the top-left corner the neighbours outside the map are clamped to the corner cell.
  const auto corner = listener.scene_part({target, source, scene, target_box(0, 0, 0.1f, 0.1f), ""});
  EXPECT_FLOAT_EQ(corner(maps + 2 * 2), 0.0f);  // left of cell 0: cell 0
  EXPECT_FLOAT_EQ(corner(maps + 2 * 4), 0.0f);  // above cell 0: cell 0
  EXPECT_FLOAT_EQ(corner(maps + 2 * 3), 1.0f);  // right: cell 1
}

TEST(Listener, RejectsInputsOfTheWrongShapeNamingTheField) {
  const Listener listener(tiny_config());
  const Eigen::VectorXf target = Eigen::VectorXf::Zero(4), source = Eigen::VectorXf::Zero(2);
  const Eigen::MatrixXf scene = Eigen::MatrixXf::Zero(2, 12);
  try {
    listener.scene_part({target, source, scene, {}, ""});
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("target feature has 4"), std::string::npos) << e.what();
  }
  const Eigen::VectorXf ok_target = Eigen::VectorXf::Zero(3);
  const Eigen::MatrixXf small_scene = Eigen::MatrixXf::Zero(2, 9);
  EXPECT_THROW(listener.scene_part({ok_target, source, small_scene, {}, ""}), std::invalid_argument);
  RelationFeatures nan{};
  nan[0] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(listener.scene_part({ok_target, source, scene, nan, ""}), std::invalid_argument);
  ListenerConfig bad = tiny_config();
  bad.hidden = 0;
  EXPECT_THROW(Listener{bad}, std::invalid_argument);
}

// Random assembled inputs: standardised scene part plus a few hash bits per column.
Eigen::MatrixXf random_inputs(const Listener& listener, int columns, std::uint64_t seed) {
  nn::Rng rng(seed);
  const auto& c = listener.config();
  Eigen::MatrixXf parts(c.scene_dim(), columns);
  std::vector<std::vector<int>> hashes;
  for (int j = 0; j < columns; ++j) {
    for (int i = 0; i < c.scene_dim(); ++i) parts(i, j) = static_cast<float>(rng.normal());
    hashes.push_back({static_cast<int>(rng.below(static_cast<std::uint64_t>(c.hash_dim)))});
  }
  return listener.assemble(parts, hashes);
}

TEST(Listener, LossGradientMatchesFiniteDifferences) {
  Listener listener(tiny_config(), 7);
  const Eigen::MatrixXf x = random_inputs(listener, 6, 3);
  const std::vector<float> labels = {1, 0, 0, 1, 1, 0};
  auto& store = listener.store();
  store.zero_grad();
  listener.loss(x, labels, /*backward=*/true);
  const std::vector<float> analytic(store.grads(), store.grads() + store.size());
  const float eps = 1e-3f;  // small enough not to cross a ReLU kink of these inputs
  int checked = 0;
  for (nn::Index i = 0; i < store.size(); ++i) {
    const float saved = store.values()[i];
    store.values()[i] = saved + eps;
    const double up = listener.loss(x, labels, false);
    store.values()[i] = saved - eps;
    const double down = listener.loss(x, labels, false);
    store.values()[i] = saved;
    const double numeric = (up - down) / (2.0 * eps);
    EXPECT_NEAR(analytic[static_cast<std::size_t>(i)], numeric, 2e-3 + 2e-2 * std::abs(numeric))
        << "scalar " << i;
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

TEST(Listener, SaveLoadKeepsTheLogitsAndRejectsOtherFiles) {
  const auto dir = std::filesystem::temp_directory_path() / "aben_listener_test";
  std::filesystem::create_directories(dir);
  ListenerConfig c = tiny_config();
  c.log_prob_weight = 0.25;
  Listener listener(c, 11);
  listener.set_scene_statistics(Eigen::VectorXf::Constant(c.scene_dim(), 0.5f),
                                Eigen::VectorXf::Constant(c.scene_dim(), 2.0f));
  const Eigen::VectorXf target = Eigen::VectorXf::Ones(3), source = Eigen::VectorXf::Ones(2);
  const Eigen::MatrixXf scene = Eigen::MatrixXf::Ones(2, 12);
  const std::vector<ListenerInput> inputs = {
      {target, source, scene, target_box(0.5f, 0.5f, 0.1f, 0.1f), "the cup"},
      {target, source, scene, target_box(0.1f, 0.5f, 0.1f, 0.1f), "a red cup"}};
  listener.save(dir / "l.ckpt", {{"note", "test"}});
  const auto loaded = Listener::load(dir / "l.ckpt");
  EXPECT_EQ(loaded->logits(inputs), listener.logits(inputs));
  EXPECT_DOUBLE_EQ(loaded->config().log_prob_weight, 0.25);

  nn::ParamStore<float> other;
  other.add("w", 2, 2, nn::Init::ones());
  nn::write_checkpoint((dir / "other.ckpt").string(), nn::checkpoint_from_store(other, "{}", {}));
  try {
    Listener::load(dir / "other.ckpt");
    FAIL() << "no throw";
  } catch (const nn::CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("not a listener"), std::string::npos) << e.what();
  }
  std::ofstream(dir / "junk.ckpt") << "not a checkpoint";
  EXPECT_THROW(Listener::load(dir / "junk.ckpt"), nn::CheckpointError);
  std::filesystem::remove_all(dir);
}

TEST(PickCandidate, TakesTheBestScoreAndTheFirstOnTies) {
  EXPECT_EQ(pick_candidate({0.0f, 2.0f, 2.0f}, {0, 0, 0}, 0.0), 1u);
  EXPECT_EQ(pick_candidate({1.0f, 1.0f}, {-1, -5}, 0.0), 0u);
  // The log-probability weight can overrule a small listener margin.
  EXPECT_EQ(pick_candidate({1.0f, 1.5f}, {-1, -5}, 0.0), 1u);
  EXPECT_EQ(pick_candidate({1.0f, 1.5f}, {-1, -5}, 0.5), 0u);
  EXPECT_THROW(pick_candidate({}, {}, 0.0), std::invalid_argument);
  EXPECT_THROW(pick_candidate({1.0f}, {0, 0}, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace aben::model
