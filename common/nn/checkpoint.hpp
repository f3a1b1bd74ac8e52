#pragma once
// One versioned binary container, aben's only one: a configuration (JSON text), a vocabulary
// (strings) and named tensors (float data), plus Adam's moments and step count when asked. Model
// files, backbones and feature caches are all written in it; `kind` ("checkpoint", "feature
// cache") only names the file in error messages.
//
// Layout (little-endian):
//   header  "ABENCKPT" | u32 version (1) | u32 flags (bit 0: optimiser state)
//           | u64 payload size | u64 FNV-1a 64 of the payload
//   payload str config | u64 n, n x str vocab | u64 n, n x tensor | [i64 adam steps]
//           str = u64 length + bytes; tensor = str name | u8 trainable | u64 rows | u64 cols
//           | f32 value[rows*cols] | [f32 m[rows*cols] | f32 v[rows*cols] if optimiser && trainable]
// Written atomically: temporary file beside the target, fsync, rename, fsync of the folder.
// Reading checks size, magic, version, checksum and every length against the bytes left before
// allocating; any problem throws CheckpointError naming the file and what is wrong.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "aben/nn/adam.hpp"
#include "aben/nn/params.hpp"

namespace aben::nn {

inline constexpr std::uint32_t kCheckpointVersion = 1;

class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct CheckpointTensor {
  std::string name;
  Index rows = 0, cols = 0;
  bool trainable = true;
  std::vector<float> value;           // rows*cols, column-major
  std::vector<float> adam_m, adam_v;  // rows*cols each when the optimiser state is saved
};

struct Checkpoint {
  std::string config;              // JSON text, opaque here
  std::vector<std::string> vocab;  // id -> token
  std::vector<CheckpointTensor> tensors;
  bool has_optimizer = false;
  std::int64_t adam_steps = 0;
  std::string source;  // the file it was read from (for error messages), empty otherwise

  const CheckpointTensor* find(const std::string& name) const;
};

void write_checkpoint(const std::string& path, const Checkpoint& checkpoint,
                      std::string_view kind = "checkpoint");
Checkpoint read_checkpoint(const std::string& path, std::string_view kind = "checkpoint");
// Only the configuration text: checks the header (magic, version, the file's length) but reads
// none of the tensors, so not the checksum either. For deciding whether a large file is stale.
std::string read_checkpoint_config(const std::string& path, std::string_view kind = "checkpoint");
// Whether the file exists and starts with the container's magic bytes.
bool has_checkpoint_magic(const std::string& path);

// Every tensor of the store (parameters and buffers), with Adam's state when adam != nullptr.
template <typename T>
Checkpoint checkpoint_from_store(const ParamStore<T>& store, std::string config,
                                 std::vector<std::string> vocab, const Adam<T>* adam = nullptr);

// Copies every tensor of the store from the checkpoint (matched by name; shapes must agree).
// Throws CheckpointError when a tensor is missing or has another shape, when the checkpoint has
// tensors the store lacks (unless allow_extra), or when adam is given but no optimiser state
// was saved.
template <typename T>
void load_store_from_checkpoint(const Checkpoint& checkpoint, ParamStore<T>& store, Adam<T>* adam = nullptr,
                                bool allow_extra = false);

}  // namespace aben::nn
