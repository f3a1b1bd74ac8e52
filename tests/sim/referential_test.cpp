#include "aben/sim/referential.hpp"

#include <gtest/gtest.h>

#include "aben/sim/scene_graph.hpp"
#include "support/scene_object.hpp"

namespace aben::sim {
namespace {

using test::scene_object;

// Furniture 0: a metal wagon with 2 levels on the left; 1 and 2: two wooden tables.
//  wagon top:    red cup(0) | apple(1) | red cup(2)
//  wagon bottom: blue glass(3) (under the apple)
//  left table:   red cup(4) | teddy bear(5)
//  right table:  green bottle(6) | green bottle(7, big)
SceneGraph scene() {
  SceneGraph g;
  g.image_id = "hand";
  g.furniture = {Furniture{0, "wagon", "metal", 2, Box{10, 100, 150, 200}, {150, 250}},
                 Furniture{1, "table", "wooden", 1, Box{200, 200, 180, 150}, {220}},
                 Furniture{2, "table", "wooden", 1, Box{420, 200, 180, 150}, {220}}};
  g.objects = {scene_object(0, "cup", "red", "small", 0, 0, 0, Box{20, 120, 20, 25}),
               scene_object(1, "apple", "red", "small", 0, 0, 1, Box{70, 125, 20, 20}),
               scene_object(2, "cup", "red", "small", 0, 0, 2, Box{120, 120, 20, 25}),
               scene_object(3, "glass", "blue", "big", 0, 1, 0, Box{65, 210, 22, 35}),
               scene_object(4, "cup", "red", "big", 1, 0, 0, Box{220, 180, 25, 30}),
               scene_object(5, "teddy bear", "brown", "big", 1, 0, 1, Box{300, 150, 50, 60}),
               scene_object(6, "bottle", "green", "small", 2, 0, 0, Box{440, 160, 20, 55}),
               scene_object(7, "bottle", "green", "big", 2, 0, 1, Box{500, 140, 25, 75})};
  g.validate();
  return g;
}

TEST(Referential, TypeAloneOfADuplicatedObjectFails) {
  const auto g = scene();
  const auto r = check_reference(g, 0, "bring me the cup");
  EXPECT_FALSE(r.passes);
  EXPECT_EQ(r.candidates, (std::vector<int>{0, 2, 4}));
  EXPECT_NE(r.reason.find("ambiguous"), std::string::npos) << r.reason;
}

TEST(Referential, UniqueTypePasses) {
  const auto g = scene();
  EXPECT_TRUE(check_reference(g, 5, "fetch the teddy bear").passes);
  EXPECT_TRUE(check_reference(g, 5, "i want the bear doll on the table").passes);
  EXPECT_TRUE(check_reference(g, 3, "grab the glass").passes);
}

TEST(Referential, ColourSizeAndSource) {
  const auto g = scene();
  EXPECT_TRUE(check_reference(g, 4, "bring me the red cup on the left-hand table").passes);
  EXPECT_TRUE(check_reference(g, 4, "take the big red cup").passes);
  EXPECT_TRUE(check_reference(g, 4, "bring me the cup from the wooden table on the left").passes);
  EXPECT_FALSE(check_reference(g, 4, "bring me the red cup on the right-hand table").passes);
  EXPECT_TRUE(check_reference(g, 7, "bring me the large green bottle").passes);
  const auto wrong = check_reference(g, 7, "bring me the small green bottle");
  EXPECT_FALSE(wrong.passes);
  EXPECT_EQ(wrong.candidates, std::vector<int>{6});
  EXPECT_NE(wrong.reason.find("not the target"), std::string::npos);
}

TEST(Referential, Relations) {
  const auto g = scene();
  EXPECT_TRUE(check_reference(g, 0, "bring me the red cup to the left of the apple").passes);
  EXPECT_TRUE(check_reference(g, 2, "bring me the cup right of the apple on the metal wagon").passes);
  EXPECT_FALSE(check_reference(g, 0, "bring me the cup next to the apple").passes);  // two cups are
  EXPECT_TRUE(check_reference(g, 1, "take the apple between the red cup and the cup").passes);
  EXPECT_TRUE(check_reference(g, 3, "grab the glass below the apple").passes);
  EXPECT_TRUE(check_reference(g, 1, "grab the apple above the blue glass").passes);
  EXPECT_FALSE(check_reference(g, 0, "grab the cup above the blue glass").passes);  // not aligned
  EXPECT_TRUE(check_reference(g, 4, "can you get me the cup next to the teddy bear").passes);
}

TEST(Referential, Levels) {
  const auto g = scene();
  EXPECT_TRUE(check_reference(g, 3, "go to the wagon and take the glass on the bottom level").passes);
  const auto top = check_reference(g, 0, "take the cup on the top level of the wagon");
  EXPECT_FALSE(top.passes);
  EXPECT_EQ(top.candidates, (std::vector<int>{0, 2}));
  // a table has one level: level words do not match it
  EXPECT_FALSE(check_reference(g, 5, "fetch the teddy bear on the top level").passes);
}

TEST(Referential, ToleratesMisspellings) {
  const auto g = scene();
  EXPECT_TRUE(check_reference(g, 7, "bring me the big grean botle").passes);
  EXPECT_TRUE(check_reference(g, 1, "take the aple beetween the red cup and the cup").passes);
  EXPECT_TRUE(check_reference(g, 7, "bring me the big greeen bottle").passes);  // one-edit slip
  EXPECT_TRUE(check_reference(g, 4, "bring me the red cup on the left-hand tabel").passes);
}

TEST(Referential, CanAsVerbIsNotACan) {
  const auto p = parse_instruction("can you get me the blue glass");
  ASSERT_TRUE(p.ok);
  EXPECT_EQ(p.description.target.kind, "glass");
  EXPECT_EQ(p.description.target.colour, "blue");
}

TEST(Referential, UnparsableSentencesFail) {
  const auto g = scene();
  const auto r = check_reference(g, 0, "go over there and do it");
  EXPECT_FALSE(r.passes);
  EXPECT_NE(r.reason.find("no object"), std::string::npos) << r.reason;
  EXPECT_THROW(check_reference(g, 99, "bring me the cup"), std::out_of_range);
}

TEST(Referential, OutcomeNamesEachFailureClass) {
  const auto g = scene();
  EXPECT_EQ(check_reference(g, 5, "fetch the teddy bear").outcome, Outcome::kUnique);
  EXPECT_EQ(check_reference(g, 0, "bring me the cup").outcome, Outcome::kAmbiguous);
  EXPECT_EQ(check_reference(g, 7, "bring me the small green bottle").outcome, Outcome::kNamesAnotherObject);
  EXPECT_EQ(check_reference(g, 5, "fetch the teddy bear on the top level").outcome,
            Outcome::kPicksOutNothing);
  EXPECT_EQ(check_reference(g, 0, "go over there and do it").outcome, Outcome::kUnparsed);
  EXPECT_STREQ(outcome_name(Outcome::kNamesAnotherObject), "names_another_object");
}

TEST(SceneGraph, JsonRoundTrip) {
  const auto g = scene();
  const nlohmann::json j = g;
  const auto back = nlohmann::json::parse(j.dump()).get<SceneGraph>();
  EXPECT_EQ(back, g);
  EXPECT_EQ(g.side_of(1), "left");
  EXPECT_EQ(g.side_of(2), "right");
  EXPECT_EQ(g.side_of(0), "");
}

TEST(SceneGraph, ValidateNamesTheProblem) {
  auto g = scene();
  g.objects[3].level = 5;
  try {
    g.validate();
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("object 3"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace aben::sim
