// The Debian package: `cpack -G DEB` writes aben_<version>_<arch>.deb with declared and computed
// Depends; unpacked with dpkg-deb -x into a temporary root, its aben-eval scores a golden file
// and its launch script runs the pipeline on 5 samples with the shipped model, writing nothing
// under the root.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>

#include "install_support.hpp"

namespace aben::install_test {
namespace {

// The .deb is made by the CTest fixture aben_deb (tests/install/CMakeLists.txt); each test
// process unpacks it into a root of its own.
class DebTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::filesystem::path(fresh_dir("deb"));
    if (std::filesystem::exists(ABEN_TEST_DEB_DIR))
      for (const auto& e : std::filesystem::directory_iterator(ABEN_TEST_DEB_DIR))
        if (std::regex_match(e.path().filename().string(), std::regex(R"(aben_[0-9.]+_[a-z0-9]+\.deb)")))
          deb_ = new std::filesystem::path(e.path());
    if (deb_)
      unpacked_ = run_command({"dpkg-deb", "-x", deb_->string(), root().string()}, *dir_, "unpack").code == 0;
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(*dir_);
    delete dir_;
    delete deb_;
  }
  void SetUp() override {
    ASSERT_NE(deb_, nullptr) << "no aben_<version>_<arch>.deb in " << ABEN_TEST_DEB_DIR
                             << ": run the CTest fixture";
    ASSERT_TRUE(unpacked_) << test::read_file((*dir_ / "unpack.err").string());
  }
  static std::filesystem::path root() { return *dir_ / "root"; }
  static std::filesystem::path* dir_;
  static std::filesystem::path* deb_;
  static bool unpacked_;
};
std::filesystem::path* DebTest::dir_ = nullptr;
std::filesystem::path* DebTest::deb_ = nullptr;
bool DebTest::unpacked_ = false;

TEST_F(DebTest, DeclaresWhatTheProgramsNeed) {
  const CommandResult depends = run_command({"dpkg-deb", "-f", deb_->string(), "Depends"}, *dir_, "depends");
  ASSERT_EQ(depends.code, 0) << depends.err;
  // Computed by dpkg-shlibdeps from the programs: the DDS, OpenCV and OpenBLAS run-time libraries.
  for (const char* p :
       {"libddsc0debian", "libopencv-core", "libopencv-dnn", "libopenblas", "libicu", "libc6"})
    EXPECT_NE(depends.out.find(p), std::string::npos) << p << " missing from Depends: " << depends.out;
  // Declared: what the programs read (METEOR's WordNet) and the scripts call.
  EXPECT_NE(depends.out.find("wordnet-base"), std::string::npos) << depends.out;
}

TEST_F(DebTest, HoldsTheProgramsModelsDocsAndScripts) {
  for (const char* f :
       {"usr/bin/aben-decoder", "usr/bin/aben-eval", "usr/bin/aben-sim", "usr/bin/aben-viz",
        "usr/share/aben/models/aben-cpu.ckpt", "usr/share/aben/models/backbone.ckpt",
        "usr/share/aben/docs/architecture.md", "usr/share/aben/launch_scripts/run_pipeline.sh",
        "usr/include/aben/text/tokenizer.hpp", "usr/lib/cmake/aben/abenConfig.cmake"})
    EXPECT_TRUE(std::filesystem::exists(root() / f)) << f;
}

TEST_F(DebTest, UnpackedEvalScoresAGoldenFileAsTheBuildTreeDoes) {
  const auto golden = *dir_ / "golden.json";
  nlohmann::json cases;
  cases["items"] = nlohmann::json::array(
      {{{"id", "same"},
        {"candidate", "bring me the red cup on the table"},
        {"references", {"bring me the red cup on the table"}}},
       {{"id", "other"},
        {"candidate", "take the green bottle from the shelf"},
        {"references", {"take the green bottle on the top shelf", "fetch the bottle from the shelf"}}}});
  std::ofstream(golden) << cases.dump();
  const auto eval = [&](const std::filesystem::path& program, const std::string& log) {
    const CommandResult r = run_command(
        {program.string(), "--golden", golden.string(), "--format", "json", "--per-item", "-"}, *dir_, log);
    EXPECT_EQ(r.code, 0) << r.err;
    return r.out;
  };
  const std::string unpacked = eval(root() / "usr/bin/aben-eval", "eval-unpacked");
  EXPECT_EQ(unpacked, eval(std::filesystem::path(ABEN_BIN_DIR) / "aben-eval", "eval-build"));
  EXPECT_NE(unpacked.find("\"Bleu_4\""), std::string::npos) << unpacked;
}

TEST_F(DebTest, UnpackedPipelineRunsFiveSamplesWithTheShippedModel) {
  const auto data = *dir_ / "data";
  const CommandResult sim = run_command(
      {(root() / "usr/bin/aben-sim").string(), "--out", data.string(), "--images", "6", "--threads", "2"},
      *dir_, "sim");
  ASSERT_EQ(sim.code, 0) << sim.err;
  const auto before = files_under(root());
  const auto xdg = *dir_ / "xdg";
  const CommandResult pipeline = run_command(
      {"bash", (root() / "usr/share/aben/launch_scripts/run_pipeline.sh").string()}, *dir_, "pipeline",
      {{"DATA", data.string()},
       {"SPLIT", "train"},
       {"LIMIT", "5"},
       {"VIZ_COUNT", "1"},
       {"XDG_DATA_HOME", xdg.string()},
       {"HOME", (*dir_ / "home").string()}},
      std::chrono::seconds(600));
  ASSERT_EQ(pipeline.code, 0) << pipeline.out << pipeline.err;
  // The installed programs, the shipped model, no build, and the table of 5 items.
  EXPECT_EQ(pipeline.out.find("building"), std::string::npos) << pipeline.out;
  EXPECT_NE(pipeline.out.find((root() / "usr/share/aben/models/aben-cpu.ckpt").string()), std::string::npos)
      << pipeline.out;
  EXPECT_NE(pipeline.out.find("METEOR"), std::string::npos) << pipeline.out;
  EXPECT_TRUE(std::regex_search(pipeline.out, std::regex(R"(\b5 (items|queries|instructions))")))
      << pipeline.out;
  // Runs go under $XDG_DATA_HOME/aben; nothing is written under the unpacked root.
  EXPECT_TRUE(std::filesystem::exists(xdg / "aben/runs")) << pipeline.out;
  EXPECT_EQ(files_under(root()), before);
}

}  // namespace
}  // namespace aben::install_test
