// The converters from the idlc-generated C samples to the domain messages (common/dds from_msg)
// on samples built from the fuzzer's bytes: strings, numbers with every bit pattern (NaN, inf),
// sequences of any length, declared sizes that agree with them or not. A rejection must be the
// documented std::invalid_argument; an accepted sample must pass msg::validate and survive
// to_msg + from_msg again (what a component forwards downstream).
//
// The samples are built field by field rather than deserialised from CDR: Cyclone DDS's own
// deserialiser is not ours to fuzz, and what it hands over always has a buffer of _length
// elements, which is what this builds too (enum fields get any 32-bit value).
#include <fuzzer/FuzzedDataProvider.h>

#include <bit>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

#include "aben/dds/convert.hpp"
#include "fuzz_support.hpp"

using namespace aben;

namespace {

class SampleFiller {
 public:
  explicit SampleFiller(FuzzedDataProvider& in) : in_(in) {}

  // A string from the wire is never null, but a default (zeroed) sample's is: both must work.
  char* string() {
    if (in_.remaining_bytes() == 0 || in_.ConsumeIntegralInRange<int>(0, 31) == 0) return nullptr;
    return dds_string_dup(in_.ConsumeRandomLengthString(256).c_str());
  }
  float any_float() { return std::bit_cast<float>(in_.ConsumeIntegral<std::uint32_t>()); }
  double any_double() { return std::bit_cast<double>(in_.ConsumeIntegral<std::uint64_t>()); }
  template <typename T>
  T integer() {
    return in_.ConsumeIntegral<T>();
  }
  bool boolean() { return in_.ConsumeBool(); }
  // A size that is mostly small, so the declared sizes can agree with a sequence's length.
  std::uint32_t dimension() {
    return in_.ConsumeBool() ? in_.ConsumeIntegralInRange<std::uint32_t>(0, 8)
                             : in_.ConsumeIntegral<std::uint32_t>();
  }
  aben_Box box() { return aben_Box{any_float(), any_float(), any_float(), any_float()}; }

  // `wanted` elements when the sizes agree and it is not too large, else a length of its own.
  std::uint32_t length(std::uint64_t wanted) {
    constexpr std::uint64_t kMaxElements = 1u << 16;
    if (in_.ConsumeBool() && wanted <= kMaxElements) return static_cast<std::uint32_t>(wanted);
    return in_.ConsumeIntegralInRange<std::uint32_t>(0, 64);
  }
  void floats(dds_sequence_float& seq, std::uint32_t n) {
    seq._buffer = n ? static_cast<float*>(dds_alloc(n * sizeof(float))) : nullptr;
    for (std::uint32_t i = 0; i < n; ++i)
      seq._buffer[i] = in_.ConsumeBool() ? 0.25f * static_cast<float>(i) : any_float();
    seq._length = seq._maximum = n;
    seq._release = true;
  }
  void bytes(dds_sequence_octet& seq, std::uint32_t n) {
    seq._buffer = n ? static_cast<std::uint8_t*>(dds_alloc(n)) : nullptr;
    for (std::uint32_t i = 0; i < n; ++i)
      seq._buffer[i] = static_cast<std::uint8_t>(i * 37u);  // contents are not checked
    seq._length = seq._maximum = n;
    seq._release = true;
  }
  void strings(dds_sequence_string& seq) {
    const auto n = in_.ConsumeIntegralInRange<std::uint32_t>(0, 8);
    seq._buffer = n ? static_cast<char**>(dds_alloc(n * sizeof(char*))) : nullptr;
    for (std::uint32_t i = 0; i < n; ++i) seq._buffer[i] = string();
    seq._length = seq._maximum = n;
    seq._release = true;
  }
  void matrix(aben_FloatMatrix& m) {
    m.rows = dimension();
    m.cols = dimension();
    floats(m.data, length(std::uint64_t{m.rows} * m.cols));
  }
  void grids(aben_FloatGrids& g) {
    g.maps = dimension();
    g.height = dimension();
    g.width = dimension();
    floats(g.data, length(std::uint64_t{g.maps} * g.height * g.width));
  }
  // An enum field: mostly one of its enumerators, else any 32-bit value, stored as the bytes a
  // sample would hold (a static_cast to the enum would itself be undefined out of its range).
  template <typename Enum>
  void enumerator(Enum& field, int enumerators) {
    const auto value = in_.ConsumeBool() ? in_.ConsumeIntegralInRange<std::int32_t>(0, enumerators - 1)
                                         : in_.ConsumeIntegral<std::int32_t>();
    static_assert(sizeof field == sizeof value);
    std::memcpy(&field, &value, sizeof value);
  }

 private:
  FuzzedDataProvider& in_;
};

void fill(SampleFiller& f, aben_FetchQuery& s) {
  s.request_id = f.string();
  s.run_id = f.string();
  s.seq = f.integer<std::uint64_t>();
  s.sample_id = f.string();
  s.image.width = f.dimension();
  s.image.height = f.dimension();
  s.image.encoding = f.boolean() ? dds_string_dup(f.boolean() ? "rgb8" : "bgr8") : f.string();
  f.bytes(s.image.data, f.length(std::uint64_t{s.image.width} * s.image.height * 3));
  s.target = f.box();
  s.source = f.box();
  f.strings(s.references);
  s.scene_graph_json = f.string();
  s.capture_time_ns = f.integer<std::int64_t>();
}

void fill(SampleFiller& f, aben_EncodedFeatures& s) {
  s.request_id = f.string();
  s.run_id = f.string();
  s.seq = f.integer<std::uint64_t>();
  s.image_width = f.dimension();
  s.image_height = f.dimension();
  s.target = f.box();
  s.source = f.box();
  const std::uint32_t channels = f.dimension();
  f.floats(s.target_feature, f.length(channels));
  f.floats(s.source_feature, f.length(channels));
  f.floats(s.x_rel, f.length(15));
  f.grids(s.scene);
  s.backbone_id = f.string();
  s.worker_id = f.string();
  s.encode_ms = f.any_double();
  s.capture_time_ns = f.integer<std::int64_t>();
}

void fill(SampleFiller& f, aben_Instruction& s) {
  s.request_id = f.string();
  s.run_id = f.string();
  s.seq = f.integer<std::uint64_t>();
  s.text = f.string();
  f.strings(s.tokens);
  f.matrix(s.linguistic_attention);
  f.grids(s.visual_attention);
  s.log_prob = f.any_float();
  s.model_id = f.string();
  s.worker_id = f.string();
  s.encode_ms = f.any_double();
  s.decode_ms = f.any_double();
  s.capture_time_ns = f.integer<std::int64_t>();
}

void fill(SampleFiller& f, aben_MetricReport& s) {
  s.run_id = f.string();
  s.sample_count = f.integer<std::uint32_t>();
  s.expected_count = f.integer<std::uint32_t>();
  s.rejected_count = f.integer<std::uint32_t>();
  for (double* d : {&s.bleu_1, &s.bleu_2, &s.bleu_3, &s.bleu_4, &s.rouge_l, &s.meteor, &s.cider})
    *d = f.boolean() ? 0.5 : f.any_double();
  s.referential_available = f.boolean();
  s.referential_success = f.boolean() ? 1.0 : f.any_double();
  s.final_report = f.boolean();
  s.model_id = f.string();
  s.report_time_ns = f.integer<std::int64_t>();
}

void fill(SampleFiller& f, aben_ComponentStatus& s) {
  f.enumerator(s.kind, 7);
  s.instance_id = f.string();
  s.host = f.string();
  s.pid = f.integer<std::int32_t>();
  f.enumerator(s.state, 6);
  s.processed_count = f.integer<std::uint64_t>();
  s.rejected_count = f.integer<std::uint64_t>();
  s.queue_length = f.integer<std::uint32_t>();
  s.mean_latency_ms = f.any_double();
  s.last_error = f.string();
  s.status_time_ns = f.integer<std::int64_t>();
}

void fill(SampleFiller& f, aben_RunControl& s) {
  s.run_id = f.string();
  f.enumerator(s.kind, 2);
  s.query_count = f.integer<std::uint32_t>();
  s.description = f.string();
  s.time_ns = f.integer<std::int64_t>();
}

template <typename Raw>
void convert(FuzzedDataProvider& in) {
  SampleFiller filler(in);
  dds::Sample<Raw> raw;  // frees what fill() allocated
  fill(filler, *raw);
  (void)dds::describe(*raw);
  using Message = decltype(dds::from_msg(*raw));
  Message message;
  try {
    message = dds::from_msg(*raw);
  } catch (const std::invalid_argument&) {
    return;
  }
  // Outside the try: an accepted sample that these refuse is a finding.
  msg::validate(message);
  const auto again = dds::to_msg(message);
  (void)dds::from_msg(*again);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  switch (in.ConsumeIntegralInRange<int>(0, 5)) {
    case 0:
      convert<aben_FetchQuery>(in);
      break;
    case 1:
      convert<aben_EncodedFeatures>(in);
      break;
    case 2:
      convert<aben_Instruction>(in);
      break;
    case 3:
      convert<aben_MetricReport>(in);
      break;
    case 4:
      convert<aben_ComponentStatus>(in);
      break;
    default:
      convert<aben_RunControl>(in);
      break;
  }
  return 0;
}
