#include "aben/util/install_paths.hpp"

#include <cstdlib>
#include <system_error>

namespace aben::util {

std::filesystem::path program_dir() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::current_path() : exe.parent_path();
}

std::filesystem::path shipped_file(std::string_view relative) {
  const auto installed = program_dir().parent_path() / "share" / "aben" / relative;
  if (std::filesystem::exists(installed)) return installed;
  const auto in_source = std::filesystem::path(ABEN_UTIL_SOURCE_DIR) / relative;
  if (std::filesystem::exists(in_source)) return in_source;
  return installed;
}

std::filesystem::path user_data_dir() {
  if (const char* xdg = std::getenv("XDG_DATA_HOME"); xdg && *xdg) return std::filesystem::path(xdg) / "aben";
  if (const char* home = std::getenv("HOME"); home && *home)
    return std::filesystem::path(home) / ".local" / "share" / "aben";
  return std::filesystem::temp_directory_path() / "aben";
}

}  // namespace aben::util
