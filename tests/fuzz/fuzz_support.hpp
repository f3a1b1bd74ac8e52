#pragma once
// Helpers of the libFuzzer targets (docs/reliability-fuzzing.md). Each target feeds the fuzzer's
// bytes to one real parser and catches only the exception types that parser documents; anything
// else that escapes LLVMFuzzerTestOneInput (another exception type, a crash, a leak, undefined
// behaviour) is reported by libFuzzer and the sanitizers as a finding.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "aben/util/log.hpp"

namespace aben::fuzz {

// The parsers warn on stderr about what they accept (a duplicated vocabulary token); at thousands
// of inputs a second that is only noise.
inline const bool kLogsSilenced = (log::set_level(log::Level::kOff), true);

// A broken invariant of a parser that did not throw: abort, so libFuzzer saves the input.
[[noreturn]] inline void finding(const char* what) {
  std::fprintf(stderr, "fuzz finding: %s\n", what);
  std::abort();
}
inline void require(bool ok, const char* what) {
  if (!ok) finding(what);
}

// One folder per process for the files the parsers read (they take paths, not bytes): in
// /dev/shm when there is one, so the fuzzer's thousands of writes a second stay in memory.
// Removed when the process exits normally (a crash leaves it for the post-mortem).
class ScratchDir {
 public:
  ScratchDir() {
    namespace fs = std::filesystem;
    const fs::path base = fs::is_directory("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path();
    path_ = base / ("aben-fuzz-" + std::to_string(::getpid()));
    fs::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

inline const std::filesystem::path& scratch_dir() {
  static const ScratchDir dir;
  return dir.path();
}

// Writes `bytes` to scratch_dir()/name and returns the path.
inline std::filesystem::path write_scratch(const std::string& name, std::string_view bytes) {
  const auto path = scratch_dir() / name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) finding("cannot write the scratch file");
  return path;
}

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

}  // namespace aben::fuzz
