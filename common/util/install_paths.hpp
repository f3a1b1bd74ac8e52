#pragma once
// Where aben's programs find what it ships and where they write, whether they run from a build
// tree or from an installed prefix (docs/architecture.md, "Installed layout").
#include <filesystem>
#include <string_view>

namespace aben::util {

// The folder of the running program (/proc/self/exe).
std::filesystem::path program_dir();

// A file aben ships, named relative to the source tree ("models/aben-cpu.ckpt",
// "launch_scripts/cyclonedds-loopback.xml"). Looked up first in <prefix>/share/aben beside the
// program's bin/ folder (an install), then in the source tree the program was built from.
// Returns the installed path when neither exists, so an error names where it was expected.
std::filesystem::path shipped_file(std::string_view relative);

// Where aben writes data sets, runs and caches: ${XDG_DATA_HOME:-$HOME/.local/share}/aben.
std::filesystem::path user_data_dir();

}  // namespace aben::util
