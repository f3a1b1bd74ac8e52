// `cmake --install` into a temporary prefix: the layout, the programs' defaults, and the
// consumer example (examples/consumer) configured with find_package(aben) and run.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "install_support.hpp"

namespace aben::install_test {
namespace {

// The prefix is made by the CTest fixture aben_installed (tests/install/CMakeLists.txt).
class InstallTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { dir_ = new std::filesystem::path(fresh_dir("install")); }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(*dir_);
    delete dir_;
  }
  void SetUp() override {
    ASSERT_TRUE(std::filesystem::exists(prefix() / "bin"))
        << "no install in " << prefix() << ": run the CTest fixture";
  }
  static std::filesystem::path prefix() { return ABEN_TEST_PREFIX; }
  static std::filesystem::path* dir_;
};
std::filesystem::path* InstallTest::dir_ = nullptr;

TEST_F(InstallTest, LaysOutProgramsHeadersPackageAndData) {
  for (const char* f : {"bin/aben-capture",
                        "bin/aben-encoder",
                        "bin/aben-decoder",
                        "bin/aben-metrics",
                        "bin/aben-eval",
                        "bin/aben-sim",
                        "bin/aben-tokenize",
                        "bin/aben-subword-vectors",
                        "bin/aben-inspect",
                        "bin/aben-train",
                        "bin/aben-viz",
                        "include/aben/text/tokenizer.hpp",
                        "include/aben/metrics/corpus.hpp",
                        "include/aben/nn/tensor.hpp",
                        "include/aben/model/aben.hpp",
                        "include/aben/msg/messages.hpp",
                        "include/aben/dds/participant.hpp",
                        "include/aben/idl/fetch_query.h",
                        "lib/libaben_text.a",
                        "lib/cmake/aben/abenConfig.cmake",
                        "lib/cmake/aben/abenConfigVersion.cmake",
                        "lib/cmake/aben/abenTargets.cmake",
                        "share/aben/idl/fetch_query.idl",
                        "share/aben/models/aben-cpu.ckpt",
                        "share/aben/models/backbone.ckpt",
                        "share/aben/launch_scripts/run_pipeline.sh",
                        "share/aben/launch_scripts/cyclonedds-loopback.xml",
                        "share/aben/docs/architecture.md"})
    EXPECT_TRUE(std::filesystem::exists(prefix() / f)) << f;
  // No benchmark or test program is installed, and aben's headers never sit beside Cyclone's.
  EXPECT_FALSE(std::filesystem::exists(prefix() / "bin/model_bench"));
  EXPECT_FALSE(std::filesystem::exists(prefix() / "bin/aben-test-fixtures"));
  EXPECT_FALSE(std::filesystem::exists(prefix() / "include/dds"));
}

TEST_F(InstallTest, ProgramsDefaultToTheInstalledModels) {
  const CommandResult r =
      run_command({(prefix() / "bin/aben-decoder").string(), "--help"}, *dir_, "decoder-help");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find((prefix() / "share/aben/models/aben-cpu.ckpt").string()), std::string::npos) << r.out;
  const CommandResult e =
      run_command({(prefix() / "bin/aben-encoder").string(), "--help"}, *dir_, "encoder-help");
  EXPECT_NE(e.out.find((prefix() / "share/aben/models/backbone.ckpt").string()), std::string::npos) << e.out;
}

TEST_F(InstallTest, ConsumerBuildsAgainstThePackageAndRuns) {
  const auto build = *dir_ / "consumer";
  const CommandResult configure =
      run_command({"cmake", "-S", std::string(ABEN_SOURCE_DIR) + "/examples/consumer", "-B", build.string(),
                   "-DCMAKE_BUILD_TYPE=Release", "-DCMAKE_PREFIX_PATH=" + prefix().string()},
                  *dir_, "consumer-configure");
  ASSERT_EQ(configure.code, 0) << configure.out << configure.err;
  const CommandResult compile =
      run_command({"cmake", "--build", build.string(), "-j2"}, *dir_, "consumer-build");
  ASSERT_EQ(compile.code, 0) << compile.out << compile.err;
  // The consumer includes the installed headers, not the source or build tree's.
  const std::string flags = test::read_file((build / "CMakeFiles/aben_consumer.dir/flags.make").string());
  EXPECT_NE(flags.find(prefix().string() + "/include"), std::string::npos) << flags;
  EXPECT_EQ(flags.find(std::string(ABEN_SOURCE_DIR) + "/common"), std::string::npos) << flags;
  EXPECT_EQ(flags.find(std::string(ABEN_BINARY_DIR) + "/include"), std::string::npos) << flags;

  const CommandResult consumer = run_command({(build / "aben_consumer").string()}, *dir_, "consumer");
  ASSERT_EQ(consumer.code, 0) << consumer.err;
  const auto out = nlohmann::json::parse(consumer.out);
  EXPECT_FALSE(out.at("tokens").empty());
  EXPECT_EQ(out.at("tokens").size(), out.at("ids").size());
  EXPECT_EQ(out.at("tokens").front(), "bring");
  for (const char* m : {"Bleu_1", "Bleu_4", "METEOR", "ROUGE_L", "CIDEr"}) {
    const double v = out.at("scores").at(m).get<double>();
    EXPECT_GT(v, 0.0) << m;
  }
  EXPECT_LE(out.at("scores").at("Bleu_1").get<double>(), 1.0);
  EXPECT_EQ(out.at("items").get<int>(), 2);
}

}  // namespace
}  // namespace aben::install_test
