// The MCAP reader (common/mcap Reader: open, then every message) on arbitrary bytes, the files
// `aben-inspect play` reads. Every rejection must be an mcap::FormatError; what is accepted must
// hand out only messages of channels it knows, with data inside the file.
#include "aben/mcap/reader.hpp"
#include "fuzz_support.hpp"

using namespace aben;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = fuzz::write_scratch("input.mcap", fuzz::as_text(data, size));
  try {
    mcap::Reader reader(path);
    reader.for_each_message([&](const mcap::MessageView& m) {
      fuzz::require(reader.channels().count(m.channel.id) == 1, "a message of an unknown channel");
      fuzz::require(m.data.size() <= size, "message data larger than the file");
      return true;
    });
  } catch (const mcap::FormatError&) {
  }
  return 0;
}
