// AbenConfig: presets, JSON round trip, errors that name the key.
#include <gtest/gtest.h>

#include "aben/model/aben.hpp"

namespace aben::model {
namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no exception)";
}

TEST(AbenConfig, PaperPresetIsTableOne) {
  const AbenConfig c = AbenConfig::preset("paper");
  EXPECT_EQ(c.preset_name, "paper");
  EXPECT_EQ(c.hidden, 768);
  EXPECT_EQ(c.embed, 768);
  EXPECT_EQ(c.gen_hidden, 768);
  EXPECT_EQ(c.vab_channels, 512);
  EXPECT_EQ(c.lstm_layers, 3);
  EXPECT_EQ(c.context, 10);
  EXPECT_TRUE(c.vab_avg_pool);
  EXPECT_EQ(c.vab_map_h(), 3);  // 2x2 average pooling of 7x7, floor
  EXPECT_THROW(AbenConfig::preset("huge"), std::invalid_argument);
}

TEST(AbenConfig, TablePresetIsTheCpuNetwork) {
  // The paper table's rows (launch_scripts/paper_table.sh): the cpu preset's sizes
  // of today, a copy that a later change of "cpu" leaves alone.
  const AbenConfig t = AbenConfig::preset("table");
  EXPECT_EQ(t.preset_name, "table");
  EXPECT_EQ(t.hidden, 128);
  EXPECT_EQ(t.embed, 128);
  EXPECT_EQ(t.gen_hidden, 128);
  EXPECT_EQ(t.vab_channels, 64);
  EXPECT_EQ(t.lstm_layers, 3);
  EXPECT_EQ(t.context, 10);
  EXPECT_TRUE(t.vab_avg_pool);
  EXPECT_TRUE(t.standardise_features);
  EXPECT_DOUBLE_EQ(t.dropout, 0.2);
  EXPECT_DOUBLE_EQ(t.feature_dropout, 0.3);
}

TEST(AbenConfig, JsonRoundTripKeepsEveryField) {
  // Every field (preset_name as preset("cpu") sets it).
  const AbenConfig c{.preset_name = "cpu",
                     .target_dim = 11,
                     .source_dim = 12,
                     .map_channels = 13,
                     .map_h = 5,
                     .map_w = 6,
                     .vab_avg_pool = false,
                     .hidden = 14,
                     .embed = 15,
                     .gen_hidden = 16,
                     .vab_channels = 17,
                     .lstm_layers = 2,
                     .context = 4,
                     .vocab_size = 99,
                     .max_length = 21,
                     .pad_id = 0,
                     .bos_id = 7,
                     .eos_id = 8,
                     .embedding = "bert",
                     .freeze_embedding = true,
                     .embedding_dim = 33,
                     .dropout = 0.25,
                     .standardise_features = false,
                     .feature_dropout = 0.125};
  const AbenConfig d = AbenConfig::from_json(nlohmann::json::parse(c.to_json().dump()));
  EXPECT_EQ(d.to_json(), c.to_json());
  EXPECT_EQ(d.bos_id, 7);
  EXPECT_EQ(d.embedding_dim, 33);
  EXPECT_DOUBLE_EQ(d.dropout, 0.25);
  EXPECT_DOUBLE_EQ(d.feature_dropout, 0.125);
  EXPECT_FALSE(d.standardise_features);
  EXPECT_EQ(d.preset_name, "cpu");
}

TEST(AbenConfig, FromJsonNamesTheBadKey) {
  AbenConfig c = AbenConfig::preset("tiny");
  c.target_dim = c.source_dim = c.map_channels = 3;
  c.vocab_size = 9;
  nlohmann::json j = c.to_json();
  auto missing = j;
  missing.erase("hidden");
  EXPECT_NE(error_of([&] { AbenConfig::from_json(missing); }).find("\"hidden\" is missing"),
            std::string::npos);
  auto wrong_type = j;
  wrong_type["context"] = "ten";
  EXPECT_NE(error_of([&] { AbenConfig::from_json(wrong_type); }).find("\"context\" must be an integer"),
            std::string::npos);
  auto wrong_bool = j;
  wrong_bool["vab_avg_pool"] = 1;
  EXPECT_NE(error_of([&] { AbenConfig::from_json(wrong_bool); }).find("vab_avg_pool"), std::string::npos);
  auto unknown = j;
  unknown["hiden"] = 5;
  EXPECT_NE(error_of([&] { AbenConfig::from_json(unknown); }).find("\"hiden\" is not a configuration key"),
            std::string::npos);
  EXPECT_THROW(AbenConfig::from_json(nlohmann::json::array()), std::invalid_argument);
  // Keys added later are optional.
  auto old = j;
  old.erase("dropout");
  old.erase("embedding_dim");
  EXPECT_EQ(AbenConfig::from_json(old).embedding_dim, 0);
}

TEST(AbenConfig, ValidateNamesTheBadField) {
  AbenConfig c = AbenConfig::preset("tiny");
  c.target_dim = c.source_dim = c.map_channels = 3;
  c.vocab_size = 9;
  EXPECT_NO_THROW(c.validate());
  auto with = [&](auto change) {
    AbenConfig d = c;
    change(d);
    return error_of([&] { d.validate(); });
  };
  EXPECT_NE(with([](AbenConfig& d) { d.target_dim = 0; }).find("target_dim"), std::string::npos);
  EXPECT_NE(with([](AbenConfig& d) { d.vocab_size = 0; }).find("vocab_size"), std::string::npos);
  EXPECT_NE(with([](AbenConfig& d) { d.eos_id = 9; }).find("eos_id"), std::string::npos);
  EXPECT_NE(with([](AbenConfig& d) { d.pad_id = d.eos_id; }).find("pad_id"), std::string::npos);
  EXPECT_NE(with([](AbenConfig& d) { d.embedding = "glove"; }).find("embedding"), std::string::npos);
  EXPECT_NE(with([](AbenConfig& d) { d.dropout = 1.0; }).find("dropout"), std::string::npos);
  EXPECT_NE(with([](AbenConfig& d) { d.map_h = 1; }).find("vab_avg_pool"), std::string::npos);
  // The model refuses an invalid configuration.
  AbenConfig bad = c;
  bad.hidden = -1;
  nn::ParamStore<float> store;
  EXPECT_THROW(Aben<float>(bad, store), std::invalid_argument);
}

TEST(AbenConfig, FitsTheBackboneAndTheVocabulary) {
  AbenConfig c = AbenConfig::preset("tiny");
  c.fit_backbone(48, nn::Spatial{5, 6});
  EXPECT_EQ(c.target_dim, 48);
  EXPECT_EQ(c.source_dim, 48);
  EXPECT_EQ(c.map_channels, 48);
  EXPECT_EQ(c.map_h, 5);
  EXPECT_EQ(c.map_w, 6);
  text::SpecialIds special;
  special.pad = 4;
  special.cls = 9;
  special.sep = 11;
  c.fit_vocabulary(321, special);
  EXPECT_EQ(c.vocab_size, 321);
  EXPECT_EQ(c.pad_id, 4);
  EXPECT_EQ(c.bos_id, 9);
  EXPECT_EQ(c.eos_id, 11);
  EXPECT_NO_THROW(c.validate());
}

}  // namespace
}  // namespace aben::model
