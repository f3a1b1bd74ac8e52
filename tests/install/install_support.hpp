#pragma once
// Running commands of the install tests: each one a child process whose output goes to files
// of the test's own folder, checked for its exit code.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "support/child_process.hpp"

namespace aben::install_test {

inline std::filesystem::path fresh_dir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() / ("aben-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

struct CommandResult {
  int code = -1;
  std::string out, err;
};

// Runs argv to completion (at most `timeout`), with stdout and stderr in <dir>/<log>.out/.err.
inline CommandResult run_command(const std::vector<std::string>& argv, const std::filesystem::path& dir,
                                 const std::string& log, const std::map<std::string, std::string>& env = {},
                                 std::chrono::seconds timeout = std::chrono::seconds(600)) {
  test::Child child(argv, (dir / log).string(), env);
  CommandResult r;
  r.code = child.wait_for(timeout).value_or(-1);
  if (r.code == -1) child.stop();
  r.out = child.out();
  r.err = child.err();
  return r;
}

// Every file under `root`, relative to it.
inline std::vector<std::string> files_under(const std::filesystem::path& root) {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(root))
    out.push_back(std::filesystem::relative(e.path(), root).string());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace aben::install_test
