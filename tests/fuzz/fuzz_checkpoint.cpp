// The checkpoint container (common/nn read_checkpoint, read_checkpoint_config) on arbitrary
// bytes (container.hpp). Every rejection must be a CheckpointError; what is accepted must agree
// between the two readers and survive write_checkpoint + read_checkpoint unchanged.
#include <string>

#include "aben/nn/checkpoint.hpp"
#include "container.hpp"
#include "fuzz_support.hpp"

using namespace aben;

namespace {

bool same(const nn::Checkpoint& a, const nn::Checkpoint& b) {
  if (a.config != b.config || a.vocab != b.vocab || a.has_optimizer != b.has_optimizer ||
      a.adam_steps != b.adam_steps || a.tensors.size() != b.tensors.size())
    return false;
  for (std::size_t i = 0; i < a.tensors.size(); ++i) {
    const auto &x = a.tensors[i], &y = b.tensors[i];
    // Bytes, not floats: NaN payloads must survive too.
    auto bytes = [](const std::vector<float>& v) {
      return std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(float));
    };
    if (x.name != y.name || x.rows != y.rows || x.cols != y.cols || x.trainable != y.trainable ||
        bytes(x.value) != bytes(y.value) || bytes(x.adam_m) != bytes(y.adam_m) ||
        bytes(x.adam_v) != bytes(y.adam_v))
      return false;
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path =
      fuzz::write_scratch("model.ckpt", fuzz::container_file(fuzz::as_text(data, size))).string();
  std::string config;
  bool config_read = false;
  try {
    config = nn::read_checkpoint_config(path);
    config_read = true;
  } catch (const nn::CheckpointError&) {
  }
  nn::Checkpoint ck;
  try {
    ck = nn::read_checkpoint(path);
  } catch (const nn::CheckpointError&) {
    return 0;
  }
  fuzz::require(config_read && config == ck.config,
                "read_checkpoint accepted what read_checkpoint_config refused");
  for (const auto& t : ck.tensors)
    fuzz::require(t.rows >= 0 && t.cols >= 0 && t.value.size() == static_cast<std::size_t>(t.rows * t.cols),
                  "a tensor's values do not match its shape");

  const std::string copy = (fuzz::scratch_dir() / "copy.ckpt").string();
  nn::write_checkpoint(copy, ck);
  fuzz::require(same(nn::read_checkpoint(copy), ck), "write + read changed the checkpoint");
  return 0;
}
