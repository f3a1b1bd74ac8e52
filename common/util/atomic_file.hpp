#pragma once
// Writes a whole file so that a reader, or a crash, never sees half of it: the bytes go to a
// temporary file in the same folder (unique per process), are flushed to disk, and the file
// is renamed over `path`; the folder is synced after the rename. The one way aben writes
// checkpoints, feature caches, predictions, scores and logs it replaces.
#include <filesystem>
#include <initializer_list>
#include <string_view>

namespace aben::util {

enum class ParentFolder { kMustExist, kCreate };

// Throws std::runtime_error naming the path and the failing step (with the system's reason);
// the temporary file is removed on failure.
void write_file_atomically(const std::filesystem::path& path, std::initializer_list<std::string_view> parts,
                           ParentFolder parent = ParentFolder::kMustExist);
inline void write_file_atomically(const std::filesystem::path& path, std::string_view content,
                                  ParentFolder parent = ParentFolder::kMustExist) {
  write_file_atomically(path, {content}, parent);
}

}  // namespace aben::util
