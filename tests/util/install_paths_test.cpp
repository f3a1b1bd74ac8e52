#include "aben/util/install_paths.hpp"

#include <gtest/gtest.h>

#include <cstdlib>

namespace {

TEST(InstallPaths, ProgramDirIsTheTestBinarysFolder) {
  EXPECT_TRUE(std::filesystem::exists(aben::util::program_dir() / "util_test"));
}

TEST(InstallPaths, ShippedFilesOfABuildTreeComeFromTheSourceTree) {
  const auto model = aben::util::shipped_file("models/aben-cpu.ckpt");
  EXPECT_EQ(model, std::filesystem::path(ABEN_SOURCE_DIR) / "models/aben-cpu.ckpt");
  EXPECT_TRUE(std::filesystem::exists(model));
}

TEST(InstallPaths, AMissingShippedFileNamesItsInstalledPlace) {
  const auto missing = aben::util::shipped_file("models/no-such.ckpt");
  EXPECT_EQ(missing, aben::util::program_dir().parent_path() / "share/aben/models/no-such.ckpt");
}

TEST(InstallPaths, UserDataFollowsXdgThenHome) {
  ::setenv("XDG_DATA_HOME", "/tmp/xdg-test", 1);
  EXPECT_EQ(aben::util::user_data_dir(), "/tmp/xdg-test/aben");
  ::unsetenv("XDG_DATA_HOME");
  ::setenv("HOME", "/tmp/home-test", 1);
  EXPECT_EQ(aben::util::user_data_dir(), "/tmp/home-test/.local/share/aben");
}

}  // namespace
