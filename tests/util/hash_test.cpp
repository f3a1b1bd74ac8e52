#include "aben/util/hash.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace aben::util {
namespace {

TEST(Fnv1a64, MatchesTheReferenceVectors) {
  EXPECT_EQ(fnv1a64("", 0), 0xcbf29ce484222325ULL);
  EXPECT_EQ(fnv1a64("a", 1), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(fnv1a64("foobar", 6), 0x85944171f73967e8ULL);
  EXPECT_EQ(fnv1a64(std::string_view("foobar")), 0x85944171f73967e8ULL);
}

TEST(Fnv1a64, IncrementalEqualsOneShot) {
  Fnv1a64 h;
  h.update("foo", 3);
  h.update("", 0);
  h.update("bar", 3);
  EXPECT_EQ(h.value(), fnv1a64("foobar"));
}

TEST(Fnv1a64, OfAFileEqualsOfItsBytesAndNamesAMissingFile) {
  const auto path = std::filesystem::temp_directory_path() / ("aben_hash_" + std::to_string(::getpid()));
  std::string bytes(200000, '\0');  // more than one read block
  for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<char>(i * 7919 % 251);
  std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  EXPECT_EQ(fnv1a64_of_file(path), fnv1a64(bytes));
  std::filesystem::remove(path);
  try {
    fnv1a64_of_file(path);
    FAIL() << "no error for a missing file";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  }
}

TEST(Hex64, IsSixteenLowercaseZeroPaddedDigits) {
  EXPECT_EQ(hex64(0), "0000000000000000");
  EXPECT_EQ(hex64(0xaf63dc4c8601ec8cULL), "af63dc4c8601ec8c");
  EXPECT_EQ(hex64(0xabcULL), "0000000000000abc");
}

}  // namespace
}  // namespace aben::util
