#include "aben/data/dataset.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "aben/data/simulated_dataset.hpp"
#include "aben/sim/referential.hpp"
#include "test_dirs.hpp"

namespace aben::data {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

SimulationConfig small_config(int images) {
  SimulationConfig c;
  c.seed = 99;
  c.images = images;
  return c;
}

// One small data set shared by the loader tests.
class SmallDataset : public ::testing::Test {
 protected:
  // CTest runs every test in its own process: the data set is generated once per build of
  // this binary and shared (written to a private folder, then renamed into place).
  static void SetUpTestSuite() {
    const auto exe_time = fs::last_write_time("/proc/self/exe").time_since_epoch().count();
    const fs::path cache =
        fs::path(ABEN_BINARY_DIR) / "tests" / ("data_small_dataset_" + std::to_string(exe_time));
    if (!fs::exists(cache / kAnnotationFile)) {
      TempDir tmp("small_dataset");
      simulate_dataset(small_config(20), tmp.path());
      std::error_code ec;
      fs::rename(tmp.path(), cache, ec);  // fails harmlessly if another process won the race
    }
    dir_ = new fs::path(cache);
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  // A copy of the data set whose annotation file is changed by `edit`.
  static std::string load_error(const std::function<void(nlohmann::json&)>& edit,
                                const std::function<void(const fs::path&)>& files = {}) {
    TempDir broken("broken");
    fs::copy((*dir_), broken.path(), fs::copy_options::recursive | fs::copy_options::overwrite_existing);
    auto j = nlohmann::json::parse(read_file(broken.path() / kAnnotationFile));
    edit(j);
    std::ofstream(broken.path() / kAnnotationFile) << j.dump();
    if (files) files(broken.path());
    try {
      load_dataset(broken.path());
    } catch (const DatasetError& e) {
      return e.what();
    }
    return "no error";
  }
  static fs::path* dir_;
};
fs::path* SmallDataset::dir_ = nullptr;

TEST_F(SmallDataset, CountsFollowThePlan) {
  const auto ds = load_dataset((*dir_));
  EXPECT_EQ(ds.images().size(), 20u);
  // 20 * 1099 / 308 = 71 targets, 20 * 2865 / 308 = 186 pairs
  EXPECT_EQ(ds.samples().size(), 71u);
  EXPECT_EQ(ds.num_pairs(), 186u);
  // splits: images 16/2/2, pairs in the paper's proportions 2295:264:306 of 186
  EXPECT_EQ(ds.num_pairs(Split::kVal), 17u);
  EXPECT_EQ(ds.num_pairs(Split::kTest), 20u);
  std::size_t val_images = 0;
  for (const auto& im : ds.images()) val_images += im.split == Split::kVal ? 1 : 0;
  EXPECT_EQ(val_images, 2u);
  for (const auto& s : ds.samples()) {
    EXPECT_GE(s.references.size(), 1u);
    EXPECT_LE(s.references.size(), 3u);
  }
}

TEST_F(SmallDataset, SplitsAreDisjointByImage) {
  const auto ds = load_dataset((*dir_));
  std::set<std::size_t> seen[3];
  for (const auto& s : ds.samples()) {
    EXPECT_EQ(s.split, ds.image_of(s).split);
    seen[static_cast<int>(s.split)].insert(s.image_index);
  }
  for (int a = 0; a < 3; ++a)
    for (int b = a + 1; b < 3; ++b)
      for (auto i : seen[a]) EXPECT_EQ(seen[b].count(i), 0u) << "image " << i << " in two splits";
  EXPECT_FALSE(seen[1].empty());
  EXPECT_FALSE(seen[2].empty());
}

TEST_F(SmallDataset, ReferencesPassTheReferentialCheck) {
  const auto ds = load_dataset((*dir_));
  for (const auto& s : ds.samples()) {
    const auto& scene = *ds.image_of(s).scene;
    for (const auto& r : s.references) {
      const auto c = sim::check_reference(scene, s.target_id, r);
      EXPECT_TRUE(c.passes) << s.id << ": " << r << ": " << c.reason;
    }
  }
}

TEST_F(SmallDataset, LabelsImagesAndCrops) {
  const auto ds = load_dataset((*dir_));
  const Sample& s = ds.samples().front();
  EXPECT_EQ(ds.object_kinds()[static_cast<std::size_t>(s.target_kind_id)], s.target_kind);
  EXPECT_EQ(ds.colours()[static_cast<std::size_t>(s.target_colour_id)], s.target_colour);
  EXPECT_EQ(ds.furniture_kinds()[static_cast<std::size_t>(s.source_kind_id)], s.source_kind);
  const cv::Mat img = ds.load_image(s);
  EXPECT_EQ(img.cols, 640);
  EXPECT_EQ(img.rows, 480);
  EXPECT_EQ(img.type(), CV_8UC3);
  const auto& im = ds.image_of(s);
  EXPECT_EQ(im.objects.size(), im.scene->objects.size());
  EXPECT_EQ(im.furniture.size(), im.scene->furniture.size());
  for (const auto& o : im.objects) {
    EXPECT_GE(o.kind_id, 0);
    EXPECT_GE(o.colour_id, 0);
  }
}

TEST_F(SmallDataset, RelationStatisticsComeFromTrainOnly) {
  const auto ds = load_dataset((*dir_));
  const RelationStats train = training_relation_stats(ds);
  for (int d = 0; d < kRelationDim; ++d) {
    EXPECT_NEAR(ds.relation_stats().mean[static_cast<std::size_t>(d)],
                train.mean[static_cast<std::size_t>(d)], 1e-5);
    EXPECT_NEAR(ds.relation_stats().std[static_cast<std::size_t>(d)], train.std[static_cast<std::size_t>(d)],
                1e-5);
  }
  std::vector<RelationFeatures> all, held_out;
  for (const auto& s : ds.samples()) {
    all.push_back(ds.relation_features(s));
    if (s.split != Split::kTrain) held_out.push_back(ds.relation_features(s));
  }
  const auto everything = model::compute_relation_stats(all);
  EXPECT_FALSE(everything == ds.relation_stats()) << "statistics must not include val/test samples";
  // standardised training features are centred
  std::vector<RelationFeatures> z;
  for (const auto* s : ds.samples(Split::kTrain)) z.push_back(ds.standardised_relation_features(*s));
  const auto zs = model::compute_relation_stats(z);
  for (int d = 0; d < kRelationDim; ++d) EXPECT_NEAR(zs.mean[static_cast<std::size_t>(d)], 0.0, 1e-4);
}

TEST_F(SmallDataset, RejectsMalformedJson) {
  TempDir broken("malformed");
  fs::copy((*dir_), broken.path(), fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  std::ofstream(broken.path() / kAnnotationFile) << "{\"images\": [";
  try {
    load_dataset(broken.path());
    FAIL();
  } catch (const DatasetError& e) {
    EXPECT_NE(std::string(e.what()).find("annotations.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("malformed JSON"), std::string::npos) << e.what();
  }
  EXPECT_THROW(load_dataset(broken.path() / "nowhere"), DatasetError);
  // Found by fuzz_dataset: a number beyond double is nlohmann's out_of_range, not a parse_error,
  // and it escaped load_dataset as an undocumented exception type.
  std::ofstream(broken.path() / kAnnotationFile) << "{\"images\": [1e999]}";
  try {
    load_dataset(broken.path());
    FAIL();
  } catch (const DatasetError& e) {
    EXPECT_NE(std::string(e.what()).find("malformed JSON"), std::string::npos) << e.what();
  }
}

TEST_F(SmallDataset, RejectsMissingImage) {
  const auto msg =
      load_error([](nlohmann::json&) {}, [](const fs::path& d) { fs::remove(d / "images/img0003.png"); });
  EXPECT_NE(msg.find("images[3] (img0003)"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'file'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("does not exist"), std::string::npos) << msg;
}

TEST_F(SmallDataset, RejectsBoxOutsideTheImage) {
  std::string id;
  const auto msg = load_error([&](nlohmann::json& j) {
    id = j["samples"][2]["id"];
    j["samples"][2]["target_box"] = {600, 100, 80, 20};
  });
  EXPECT_NE(msg.find("samples[2] (" + id + ")"), std::string::npos) << msg;
  EXPECT_NE(msg.find("target_box"), std::string::npos) << msg;
  EXPECT_NE(msg.find("outside"), std::string::npos) << msg;
}

TEST_F(SmallDataset, RejectsEmptyReference) {
  const auto msg = load_error([](nlohmann::json& j) { j["samples"][4]["references"][0] = "  "; });
  EXPECT_NE(msg.find("samples[4]"), std::string::npos) << msg;
  EXPECT_NE(msg.find("references[0]"), std::string::npos) << msg;
  const auto none =
      load_error([](nlohmann::json& j) { j["samples"][4]["references"] = nlohmann::json::array(); });
  EXPECT_NE(none.find("no reference"), std::string::npos) << none;
}

TEST_F(SmallDataset, RejectsUnknownSplit) {
  const auto msg = load_error([](nlohmann::json& j) { j["images"][1]["split"] = "holdout"; });
  EXPECT_NE(msg.find("images[1]"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'split'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("holdout"), std::string::npos) << msg;
}

TEST_F(SmallDataset, RejectsMissingOrMistypedFields) {
  const auto missing = load_error([](nlohmann::json& j) { j["samples"][0].erase("source_box"); });
  EXPECT_NE(missing.find("samples[0]"), std::string::npos) << missing;
  EXPECT_NE(missing.find("'source_box': missing"), std::string::npos) << missing;
  const auto label = load_error([](nlohmann::json& j) { j["samples"][1]["target"]["kind"] = "spaceship"; });
  EXPECT_NE(label.find("spaceship"), std::string::npos) << label;
  const auto stats = load_error([](nlohmann::json& j) { j["relation_stats"]["std"] = {1, 2}; });
  EXPECT_NE(stats.find("relation_stats"), std::string::npos) << stats;
}

// Found while fuzzing the loader (tests/fuzz/fuzz_dataset.cpp): an integer beyond int was
// wrapped (a width of 2^32 + 640 read as 640, so the data set loaded), and a float where the scene
// graph has an integer was cast to int, which is undefined behaviour for 1e30 (UBSan fails this
// test without the fix).
TEST_F(SmallDataset, RejectsIntegersOutOfRangeAndFloatsForIntegers) {
  const auto width = load_error([](nlohmann::json& j) { j["images"][0]["width"] = 4294967936ULL; });
  EXPECT_NE(width.find("images[0]"), std::string::npos) << width;
  EXPECT_NE(width.find("'width'"), std::string::npos) << width;
  EXPECT_NE(width.find("out of range"), std::string::npos) << width;
  const auto negative = load_error([](nlohmann::json& j) { j["images"][0]["height"] = -4294966816LL; });
  EXPECT_NE(negative.find("out of range"), std::string::npos) << negative;

  const auto huge_float =
      load_error([](nlohmann::json& j) { j["images"][0]["scene"]["objects"][0]["furniture"] = 1e30; });
  EXPECT_NE(huge_float.find("images[0]"), std::string::npos) << huge_float;
  EXPECT_NE(huge_float.find("furniture: expected an integer"), std::string::npos) << huge_float;
  const auto wrapped =
      load_error([](nlohmann::json& j) { j["images"][0]["scene"]["width"] = 4294967936ULL; });
  EXPECT_NE(wrapped.find("width: expected an integer"), std::string::npos) << wrapped;
}

TEST(SimulatedDataset, SameSeedGivesByteIdenticalFiles) {
  TempDir a("det_a"), b("det_b"), c("det_c");
  SimulationConfig cfg = small_config(4);
  cfg.threads = 2;
  simulate_dataset(cfg, a.path());
  cfg.threads = 1;  // the thread count must not matter
  simulate_dataset(cfg, b.path());
  EXPECT_EQ(read_file(a.path() / kAnnotationFile), read_file(b.path() / kAnnotationFile));
  for (const auto& e : fs::directory_iterator(a.path() / "images"))
    EXPECT_EQ(read_file(e.path()), read_file(b.path() / "images" / e.path().filename())) << e.path();
  cfg.seed = 100;
  simulate_dataset(cfg, c.path());
  EXPECT_NE(read_file(a.path() / kAnnotationFile), read_file(c.path() / kAnnotationFile));
}

TEST(SimulatedDataset, RejectsImpossiblePlans) {
  TempDir d("impossible");
  SimulationConfig cfg = small_config(5);
  cfg.pairs = 1000;
  EXPECT_THROW(simulate_dataset(cfg, d.path()), std::invalid_argument);
  cfg = small_config(2);
  EXPECT_THROW(simulate_dataset(cfg, d.path()), std::invalid_argument);
}

TEST(Split, Names) {
  EXPECT_EQ(parse_split("validation"), Split::kVal);
  EXPECT_STREQ(split_name(Split::kTest), "test");
  EXPECT_THROW(parse_split("dev"), std::invalid_argument);
}

}  // namespace
}  // namespace aben::data
