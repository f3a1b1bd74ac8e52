#include "aben/util/atomic_file.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace aben::util {
namespace {

namespace fs = std::filesystem;

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

class AtomicFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("aben_atomic_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(AtomicFile, WritesThePartsInOrderCreatingTheFolderOnlyWhenAskedAndReplacesAnOldFile) {
  const fs::path p = dir_ / "sub" / "x.bin";
  EXPECT_THROW(write_file_atomically(p, "x"), std::runtime_error);  // no folder yet
  write_file_atomically(p, {"head", std::string_view("\0body", 5), ""}, ParentFolder::kCreate);
  EXPECT_EQ(read(p), std::string("head\0body", 9));
  write_file_atomically(p, "new");
  EXPECT_EQ(read(p), "new");
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(p.parent_path())) files += e.is_regular_file();
  EXPECT_EQ(files, 1u) << "a temporary file was left behind";
}

TEST_F(AtomicFile, AFailureNamesThePathAndLeavesTheOldFileAlone) {
  fs::create_directories(dir_);
  const fs::path blocker = dir_ / "file";
  write_file_atomically(blocker, "kept");
  try {
    write_file_atomically(blocker / "below.bin", "x", ParentFolder::kCreate);  // the parent is a file
    FAIL() << "writing below a file succeeded";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("file"), std::string::npos) << e.what();
  }
  EXPECT_EQ(read(blocker), "kept");
}

}  // namespace
}  // namespace aben::util
