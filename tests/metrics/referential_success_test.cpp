#include "aben/metrics/referential_success.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "aben/data/simulated_dataset.hpp"
#include "aben/metrics/caption_io.hpp"
#include "aben/metrics/report.hpp"
#include "aben/metrics/scene_targets.hpp"
#include "hand_scene.hpp"
#include "support/error_message.hpp"
#include "support/scratch_dir.hpp"

namespace aben::metrics {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test::hand_scene;

std::vector<CaptionItem> hand_items() {
  return {{"type-only", "bring me the cup", {"bring me the red cup to the left of the apple"}},
          {"relation",
           "bring me the red cup to the left of the apple",
           {"bring me the red cup left of the apple"}},
          {"no-scene", "bring me the teddy bear", {"bring me the teddy bear"}},
          {"colour", "take the blue glass", {"take the glass on the wagon"}}};
}

// Per-item scores of `items` without METEOR (the referential check needs no WordNet).
CorpusScores per_item_scores(const std::vector<CaptionItem>& items) {
  ScoreOptions opt;
  opt.per_item = true;
  opt.compute_meteor = false;
  return score_corpus(items, opt);
}

SceneTable hand_table() {
  SceneTable t;
  t["type-only"] = {hand_scene(), 0, "hand:1"};
  t["relation"] = {hand_scene(), 0, "hand:2"};
  t["colour"] = {hand_scene(), 3, "hand:4"};
  return t;
}

TEST(ReferentialSuccess, TypeOfADuplicatedObjectFailsColourAndRelationPass) {
  const auto items = hand_items();
  CorpusScores s = per_item_scores(items);
  EXPECT_EQ(add_referential_success(s, items, hand_table(), 1), 3u);
  ASSERT_EQ(s.items.size(), 4u);
  ASSERT_TRUE(s.items[0].referential_success.has_value());
  EXPECT_EQ(*s.items[0].referential_success, 0.0);
  EXPECT_NE(s.items[0].referential_reason.find("ambiguous"), std::string::npos)
      << s.items[0].referential_reason;
  ASSERT_TRUE(s.items[1].referential_success.has_value());
  EXPECT_EQ(*s.items[1].referential_success, 1.0) << s.items[1].referential_reason;
  EXPECT_FALSE(s.items[2].referential_success.has_value());  // no scene: not scored
  EXPECT_TRUE(s.items[2].referential_reason.empty());
  EXPECT_EQ(*s.items[3].referential_success, 1.0) << s.items[3].referential_reason;
  // Share over the 3 scored items only, not the 4 items.
  EXPECT_EQ(s.referential_scored, 3u);
  EXPECT_EQ(s.referential_passed, 2u);
  ASSERT_TRUE(s.referential_success.has_value());
  EXPECT_DOUBLE_EQ(*s.referential_success, 2.0 / 3.0);
  EXPECT_EQ(s.n_items, 4u);
}

TEST(ReferentialSuccess, CorpusShareWithoutPerItemAndSameOnTwoThreads) {
  const auto items = hand_items();
  ScoreOptions opt;
  opt.compute_meteor = false;
  CorpusScores a = score_corpus(items, opt), b = a;
  add_referential_success(a, items, hand_table(), 1);
  add_referential_success(b, items, hand_table(), 2);
  EXPECT_TRUE(a.items.empty());
  ASSERT_TRUE(a.referential_success.has_value());
  EXPECT_DOUBLE_EQ(*a.referential_success, 2.0 / 3.0);
  EXPECT_EQ(a.referential_success, b.referential_success);
  // The n-gram scores are untouched.
  EXPECT_EQ(a.bleu, score_corpus(items, opt).bleu);
}

TEST(ReferentialSuccess, NoItemWithASceneLeavesItEmpty) {
  const std::vector<CaptionItem> items = {{"x", "bring me the cup", {"the cup"}}};
  CorpusScores s = score_corpus(items, {});
  EXPECT_EQ(add_referential_success(s, items, hand_table()), 0u);
  EXPECT_FALSE(s.referential_success.has_value());
  EXPECT_EQ(s.referential_scored, 0u);
}

TEST(ReferentialSuccess, TargetNotInItsSceneIsNamed) {
  const std::vector<CaptionItem> items = {{"bad", "bring me the cup", {"the cup"}}};
  SceneTable t;
  t["bad"] = {hand_scene(), 9, "scenes.jsonl:7"};
  CorpusScores s = score_corpus(items, {});
  try {
    add_referential_success(s, items, t);
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("scenes.jsonl:7 (id \"bad\")"), std::string::npos) << what;
    EXPECT_NE(what.find("target_id 9 is not an object of scene \"hand\""), std::string::npos) << what;
  }
}

TEST(ReferentialSuccess, PerItemScoresMustMatchTheItems) {
  auto items = hand_items();
  CorpusScores s = per_item_scores(items);
  std::swap(items[0], items[1]);
  EXPECT_THROW(add_referential_success(s, items, hand_table()), std::invalid_argument);
  items.pop_back();
  EXPECT_THROW(add_referential_success(s, items, hand_table()), std::invalid_argument);
}

TEST(ReferentialSuccess, ReportsNameItReferential) {
  const auto items = hand_items();
  CorpusScores s = per_item_scores(items);
  add_referential_success(s, items, hand_table());
  std::ostringstream js, csv, text, jl, icsv;
  write_corpus_report(js, s, ReportFormat::kJson);
  const json j = json::parse(js.str());
  EXPECT_DOUBLE_EQ(j.at("Referential_success").get<double>(), 2.0 / 3.0);
  EXPECT_EQ(j.at("Referential_items").get<int>(), 3);
  write_corpus_report(csv, s, ReportFormat::kCsv);
  EXPECT_NE(csv.str().find("\nReferential_success,0.66666666666666"), std::string::npos) << csv.str();
  EXPECT_NE(csv.str().find("\nReferential_items,3\n"), std::string::npos) << csv.str();
  write_corpus_report(text, s, ReportFormat::kText);
  EXPECT_NE(text.str().find(
                "Referential   0.666667  (2 of 3 items with a scene pass; 1 without a scene not scored)"),
            std::string::npos)
      << text.str();
  write_per_item(jl, s, false);
  std::istringstream lines(jl.str());
  std::string line;
  std::vector<json> rows;
  while (std::getline(lines, line)) rows.push_back(json::parse(line));
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0].at("Referential_success").get<double>(), 0.0);
  EXPECT_NE(rows[0].at("referential_reason").get<std::string>().find("ambiguous"), std::string::npos);
  EXPECT_EQ(rows[1].at("Referential_success").get<double>(), 1.0);
  EXPECT_FALSE(rows[2].contains("Referential_success"));
  write_per_item(icsv, s, true);
  EXPECT_EQ(icsv.str().rfind(
                "id,Bleu_1,Bleu_2,Bleu_3,Bleu_4,ROUGE_L,CIDEr,Referential_success,referential_reason\n", 0),
            0u)
      << icsv.str();
  EXPECT_NE(icsv.str().find("\nno-scene,"), std::string::npos);
  EXPECT_NE(icsv.str().find(",,\n"), std::string::npos);  // the unscored item's empty cells
}

class SceneFiles : public ::testing::Test {
 protected:
  std::string write(const std::string& name, const std::string& text) {
    return dir_.write(name, text).string();
  }
  std::string error_of(const std::string& path) {
    return aben::test::error_message<CaptionInputError>([&] { read_scene_targets(path); });
  }
  aben::test::ScratchDir dir_{"aben_refsucc"};
};

TEST_F(SceneFiles, JsonLinesAndArrayRoundTrip) {
  const json scene = hand_scene();
  const std::string jl =
      write("s.jsonl", json{{"id", "a"}, {"target_id", 0}, {"scene", scene}}.dump() + "\n" +
                           json{{"id", 7}, {"target_id", 5}, {"scene", scene.dump()}}.dump() + "\n");
  const SceneTable t = read_scene_targets(jl);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t.at("a").scene, hand_scene());
  EXPECT_EQ(t.at("a").target_id, 0);
  EXPECT_EQ(t.at("a").where, jl + ":1");
  EXPECT_EQ(t.at("7").target_id, 5);  // integer id, scene given as a JSON string
  const std::string arr =
      write("s.json", json::array({{{"id", "a"}, {"target_id", 3}, {"scene", scene}}}).dump());
  EXPECT_EQ(read_scene_targets(arr).at("a").target_id, 3);
}

TEST_F(SceneFiles, ErrorsNameFileLineAndField) {
  const json scene = hand_scene();
  const auto line = [&](const json& j) {
    return json{{"id", "a"}, {"target_id", 0}, {"scene", scene}}.dump() + "\n" + j.dump() + "\n";
  };
  EXPECT_NE(error_of(write("a.jsonl", line({{"id", "b"}, {"scene", scene}})))
                .find("a.jsonl:2 (id \"b\"): missing field \"target_id\""),
            std::string::npos);
  EXPECT_NE(error_of(write("b.jsonl", line({{"id", "b"}, {"target_id", "x"}, {"scene", scene}})))
                .find("b.jsonl:2 (id \"b\"): field \"target_id\" must be an integer"),
            std::string::npos);
  EXPECT_NE(
      error_of(write("c.jsonl", line({{"id", "b"}, {"target_id", 9}, {"scene", scene}})))
          .find("c.jsonl:2 (id \"b\"): field \"target_id\": target_id 9 is not an object of scene \"hand\""),
      std::string::npos);
  json no_objects = scene;
  no_objects.erase("objects");
  const std::string e =
      error_of(write("d.jsonl", line({{"id", "b"}, {"target_id", 0}, {"scene", no_objects}})));
  EXPECT_NE(e.find("d.jsonl:2 (id \"b\"): field \"scene\""), std::string::npos) << e;
  EXPECT_NE(e.find("objects"), std::string::npos) << e;
  json bad_level = scene;
  bad_level["objects"][0]["level"] = 5;
  EXPECT_NE(error_of(write("e.jsonl", line({{"id", "b"}, {"target_id", 0}, {"scene", bad_level}})))
                .find("e.jsonl:2 (id \"b\"): field \"scene\": scene hand: object 0: level 5 out of range"),
            std::string::npos);
  EXPECT_NE(error_of(write("f.jsonl", line({{"id", "a"}, {"target_id", 1}, {"scene", scene}})))
                .find("f.jsonl:2: duplicate id \"a\" (first at"),
            std::string::npos);
  EXPECT_NE(error_of(write("g.jsonl", line({{"id", "b"}, {"target_id", 0}})))
                .find("g.jsonl:2 (id \"b\"): missing field \"scene\""),
            std::string::npos);
  EXPECT_NE(error_of(write("h.jsonl", line({{"id", "b"}, {"target_id", 0}, {"scene", 3}})))
                .find("field \"scene\" must be a scene-graph object, got number"),
            std::string::npos);
}

TEST(SceneTargetsFromDataset, EverySampleWithASceneAndItsReferencesPass) {
  const aben::test::ScratchDir dir("aben_refsucc_ds");
  data::SimulationConfig cfg;
  cfg.seed = 7;
  cfg.images = 6;
  data::simulate_dataset(cfg, dir.path());
  const data::Dataset ds = data::load_dataset(dir.path());
  const SceneTable t = scene_targets_from_dataset(ds);
  EXPECT_EQ(t.size(), ds.samples().size());
  std::vector<CaptionItem> items;
  for (const auto& s : ds.samples()) {
    ASSERT_TRUE(t.count(s.id)) << s.id;
    EXPECT_EQ(t.at(s.id).target_id, s.target_id);
    EXPECT_NE(t.at(s.id).where.find(s.id), std::string::npos);
    items.push_back({s.id, s.references.front(), s.references});
  }
  items.push_back({"unknown", "bring me it", {"bring me the cup"}});
  CorpusScores scores = score_corpus(items, {});
  EXPECT_EQ(add_referential_success(scores, items, t), ds.samples().size());
  EXPECT_EQ(scores.referential_success, 1.0);  // the simulator's references are unique by construction
}

}  // namespace
}  // namespace aben::metrics
