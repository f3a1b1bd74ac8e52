#include "aben/util/progress.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

namespace aben {
namespace {

std::string read_all(std::FILE* f) {
  std::rewind(f);
  std::string text;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) text.append(buf, n);
  return text;
}

TEST(ProgressBar, PrintsALineAtEachQuarterOffTerminal) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  {
    ProgressBar bar("work", 100, f);
    for (int i = 0; i < 100; ++i) bar.advance(1, "loss 1.0");
  }
  const std::string text = read_all(f);
  std::fclose(f);
  // 0%, then each quarter up to 100%: 5 lines, the last at 100%.
  int lines = 0;
  for (char c : text) lines += c == '\n';
  EXPECT_EQ(lines, 5);
  EXPECT_NE(text.find(" 25% 25/100"), std::string::npos) << text;
  EXPECT_NE(text.find(" 75% 75/100"), std::string::npos) << text;
  EXPECT_NE(text.find("100% 100/100"), std::string::npos);
  EXPECT_NE(text.find("loss 1.0"), std::string::npos);
}

TEST(ProgressBar, NeverPassesTheTotal) {
  std::FILE* f = std::tmpfile();
  ProgressBar bar("x", 3, f);
  bar.advance(10);
  EXPECT_EQ(bar.done(), 3);
  bar.finish();
  std::fclose(f);
}

TEST(FormatDuration, MinutesAndHours) {
  EXPECT_EQ(format_duration(0), "00:00");
  EXPECT_EQ(format_duration(125), "02:05");
  EXPECT_EQ(format_duration(3723), "1:02:03");
  EXPECT_EQ(format_duration(-1), "--:--");
}

}  // namespace
}  // namespace aben
