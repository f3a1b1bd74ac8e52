#pragma once
// Small file helpers of the training library.
#include <filesystem>
#include <string>
#include <string_view>

namespace aben::train {

// Writes `content` to `path` through a temporary file in the same folder and a rename, so a
// reader (or a crash) never sees half a file. Creates the parent folder. Throws
// std::runtime_error naming the path on failure.
void write_file_atomically(const std::filesystem::path& path, std::string_view content);

}  // namespace aben::train
