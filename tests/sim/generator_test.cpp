#include <gtest/gtest.h>

#include <set>

#include "aben/sim/instruction_writer.hpp"
#include "aben/sim/referential.hpp"
#include "aben/sim/scene_generator.hpp"
#include "aben/sim/vocabulary.hpp"

namespace aben::sim {
namespace {

TEST(Generator, DeterministicFromSeed) {
  const Scene a = generate_scene(123), b = generate_scene(123), c = generate_scene(124);
  EXPECT_EQ(a.graph, b.graph);
  ASSERT_EQ(a.image.size(), b.image.size());
  EXPECT_EQ(cv::norm(a.image, b.image, cv::NORM_INF), 0.0);
  EXPECT_FALSE(a.graph == c.graph);
}

TEST(Generator, ImagesAndBoxes) {
  for (std::uint64_t seed = 0; seed < 6; ++seed) {
    const Scene s = generate_scene(seed);
    EXPECT_EQ(s.image.cols, 640);
    EXPECT_EQ(s.image.rows, 480);
    EXPECT_EQ(s.image.type(), CV_8UC3);
    EXPECT_NO_THROW(s.graph.validate());
    EXPECT_GE(s.graph.objects.size(), 6u);
    for (const auto& o : s.graph.objects) {
      EXPECT_GT(o.box.w, 3);
      EXPECT_GT(o.box.h, 3);
      // an object stands on its furniture: its box overlaps the furniture's columns
      const auto& f = s.graph.furniture_of(o.furniture);
      EXPECT_LT(o.box.x, f.box.right());
      EXPECT_GT(o.box.right(), f.box.x);
    }
    // the image is not flat: shading and noise
    cv::Scalar mean, sd;
    cv::meanStdDev(s.image, mean, sd);
    EXPECT_GT(sd[0], 10);
  }
}

TEST(Generator, VocabularyIsCoveredAcrossScenes) {
  std::set<std::string> kinds, furniture, colours;
  int ambiguous = 0, total = 0;
  for (std::uint64_t seed = 0; seed < 25; ++seed) {
    const Scene s = generate_scene(seed * 7919);
    for (const auto& f : s.graph.furniture) furniture.insert(f.kind);
    for (const auto& o : s.graph.objects) {
      kinds.insert(o.kind);
      colours.insert(o.colour);
      ambiguous += type_ambiguous(s.graph, o.id) ? 1 : 0;
      ++total;
    }
  }
  EXPECT_GE(furniture.size(), 6u);
  EXPECT_GE(kinds.size(), 15u);
  EXPECT_GE(colours.size(), 9u);
  EXPECT_GT(ambiguous, total * 2 / 5) << "kinds must repeat inside scenes";
}

TEST(Writer, EveryReferencePassesAndTheyDiffer) {
  int written = 0;
  for (std::uint64_t seed = 0; seed < 8; ++seed) {
    const Scene s = generate_scene(seed + 1000);
    Rng rng(seed);
    WriterConfig cfg;
    cfg.misspelling_rate = 0.5;
    for (const auto& o : s.graph.objects) {
      const auto refs = write_references(s.graph, o.id, 3, rng, cfg);
      std::set<std::string> distinct(refs.begin(), refs.end());
      EXPECT_EQ(distinct.size(), refs.size());
      for (const auto& r : refs) {
        ++written;
        const auto c = check_reference(s.graph, o.id, r);
        EXPECT_TRUE(c.passes) << r << ": " << c.reason;
        EXPECT_FALSE(r.empty());
        EXPECT_NE(r.back(), '.');
        for (char ch : r) EXPECT_FALSE(ch >= 'A' && ch <= 'Z') << r;
      }
    }
  }
  EXPECT_GT(written, 100);
}

TEST(Writer, UniqueDescriptionsReallyAreUnique) {
  const Scene s = generate_scene(77);
  for (const auto& o : s.graph.objects)
    for (const auto& d : unique_descriptions(s.graph, o.id))
      EXPECT_EQ(evaluate(s.graph, d), std::vector<int>{o.id});
}

TEST(Writer, ThreeLabelerStyles) {
  // each labeler has its own verbs
  const Scene s = generate_scene(5);
  Rng rng(1);
  std::set<std::string> first_words[3];
  for (const auto& o : s.graph.objects) {
    const auto d = unique_descriptions(s.graph, o.id);
    if (d.empty()) continue;
    for (int style = 0; style < 3; ++style)
      for (int k = 0; k < 5; ++k) {
        const auto sentence = render_sentence(d.front(), style, rng);
        first_words[style].insert(sentence.substr(0, sentence.find(' ')));
      }
  }
  for (const auto& w : first_words[0]) EXPECT_TRUE(w == "bring" || w == "fetch" || w == "please") << w;
  for (const auto& w : first_words[1])
    EXPECT_TRUE(w == "go" || w == "grab" || w == "take" || w == "pick") << w;
  for (const auto& w : first_words[2]) EXPECT_TRUE(w == "i" || w == "can" || w == "please") << w;
}

}  // namespace
}  // namespace aben::sim
