#include "aben/dds/convert.hpp"

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "aben/util/log.hpp"

namespace aben::dds {
namespace {

using RowMajor = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
// Largest image side accepted from the wire (guards the size arithmetic and cv::Mat).
constexpr std::uint32_t kMaxImageSide = 1u << 15;

[[noreturn]] void fail(const std::string& field, const std::string& what) {
  throw std::invalid_argument(field + ": " + what);
}

std::string str(const char* s) { return s ? std::string(s) : std::string(); }

char* dup(const std::string& s) { return dds_string_dup(s.c_str()); }

// A peer's string as a log line shows it (cut at 200 bytes).
std::string shown(const char* s) { return log::clip(str(s)); }

template <typename T>
T* alloc_array(std::size_t n) {
  return n == 0 ? nullptr : static_cast<T*>(dds_alloc(n * sizeof(T)));
}

void fill_floats(dds_sequence_float& seq, const float* data, std::size_t n) {
  seq._buffer = alloc_array<float>(n);
  if (n) std::memcpy(seq._buffer, data, n * sizeof(float));
  seq._length = seq._maximum = static_cast<std::uint32_t>(n);
  seq._release = true;
}

void fill_strings(dds_sequence_string& seq, const std::vector<std::string>& v) {
  seq._buffer = alloc_array<char*>(v.size());
  seq._maximum = static_cast<std::uint32_t>(v.size());
  seq._release = true;
  for (std::size_t i = 0; i < v.size(); ++i) {
    seq._buffer[i] = dup(v[i]);
    seq._length = static_cast<std::uint32_t>(i + 1);
  }
}

std::vector<std::string> read_strings(const dds_sequence_string& seq, const std::string& field) {
  if (seq._length > 0 && !seq._buffer)
    fail(field, "length " + std::to_string(seq._length) + " with no buffer");
  std::vector<std::string> out;
  out.reserve(seq._length);
  for (std::uint32_t i = 0; i < seq._length; ++i) out.push_back(str(seq._buffer[i]));
  return out;
}

Eigen::VectorXf read_vector(const dds_sequence_float& seq, const std::string& field) {
  if (seq._length > 0 && !seq._buffer)
    fail(field, "length " + std::to_string(seq._length) + " with no buffer");
  Eigen::VectorXf v(seq._length);
  if (seq._length) std::memcpy(v.data(), seq._buffer, seq._length * sizeof(float));
  return v;
}

void fill_vector(dds_sequence_float& seq, const Eigen::VectorXf& v) {
  fill_floats(seq, v.data(), static_cast<std::size_t>(v.size()));
}

void fill_matrix(aben_FloatMatrix& out, const Eigen::MatrixXf& m) {
  out.rows = static_cast<std::uint32_t>(m.rows());
  out.cols = static_cast<std::uint32_t>(m.cols());
  const std::size_t n = static_cast<std::size_t>(m.size());
  out.data._buffer = alloc_array<float>(n);
  out.data._length = out.data._maximum = static_cast<std::uint32_t>(n);
  out.data._release = true;
  if (n) Eigen::Map<RowMajor>(out.data._buffer, m.rows(), m.cols()) = m;
}

Eigen::MatrixXf read_matrix(const aben_FloatMatrix& in, const std::string& field) {
  const std::uint64_t expected = std::uint64_t{in.rows} * in.cols;
  if (in.data._length != expected)
    fail(field + ".data", std::to_string(in.data._length) +
                              " values, expected rows*cols = " + std::to_string(in.rows) + "*" +
                              std::to_string(in.cols) + " = " + std::to_string(expected));
  if (expected && !in.data._buffer) fail(field + ".data", "no buffer");
  if (expected == 0) return Eigen::MatrixXf(in.rows, in.cols);
  return Eigen::Map<const RowMajor>(in.data._buffer, in.rows, in.cols);
}

void fill_grids(aben_FloatGrids& out, const msg::GridMaps& g) {
  out.maps = static_cast<std::uint32_t>(g.maps());
  out.height = static_cast<std::uint32_t>(g.height);
  out.width = static_cast<std::uint32_t>(g.width);
  const std::size_t n = static_cast<std::size_t>(g.values.size());
  out.data._buffer = alloc_array<float>(n);
  out.data._length = out.data._maximum = static_cast<std::uint32_t>(n);
  out.data._release = true;
  if (n) Eigen::Map<RowMajor>(out.data._buffer, g.values.rows(), g.values.cols()) = g.values;
}

msg::GridMaps read_grids(const aben_FloatGrids& in, const std::string& field) {
  const std::uint64_t plane = std::uint64_t{in.height} * in.width;
  const std::uint64_t expected = plane * in.maps;
  if (in.data._length != expected)
    fail(field + ".data", std::to_string(in.data._length) + " values, expected maps*height*width = " +
                              std::to_string(in.maps) + "*" + std::to_string(in.height) + "*" +
                              std::to_string(in.width) + " = " + std::to_string(expected));
  if (plane > static_cast<std::uint64_t>(std::numeric_limits<int>::max()))
    fail(field + ".height",
         "grid " + std::to_string(in.height) + "x" + std::to_string(in.width) + " is too large");
  if (expected && !in.data._buffer) fail(field + ".data", "no buffer");
  msg::GridMaps g;
  g.height = static_cast<int>(in.height);
  g.width = static_cast<int>(in.width);
  if (expected == 0) {
    g.values.resize(in.maps, static_cast<Eigen::Index>(plane));
  } else {
    g.values = Eigen::Map<const RowMajor>(in.data._buffer, in.maps, static_cast<Eigen::Index>(plane));
  }
  return g;
}

aben_Box to_raw(const Box& b) { return aben_Box{b.x, b.y, b.w, b.h}; }
Box from_raw(const aben_Box& b) { return Box{b.x, b.y, b.w, b.h}; }

// A generated enum field as the integer it holds: loading a C++ enum outside its enumerators'
// range is undefined (UBSan: "not a valid value"), and a raw sample may hold any 32-bit value.
template <typename Enum>
long long raw_value(const Enum& field) {
  std::underlying_type_t<Enum> value;
  std::memcpy(&value, &field, sizeof value);
  return static_cast<long long>(value);
}

void require_key(const char* s, const char* field) {
  if (!s || !*s) fail(field, "must not be empty");
}

}  // namespace

void set_bytes(dds_sequence_octet& seq, const void* data, std::size_t size) {
  if (seq._release) dds_free(seq._buffer);
  seq._buffer = alloc_array<std::uint8_t>(size);
  if (size) std::memcpy(seq._buffer, data, size);
  seq._length = seq._maximum = static_cast<std::uint32_t>(size);
  seq._release = true;
}

void set_string(char*& field, std::string_view value) {
  dds_free(field);
  field = dds_string_dup(std::string(value).c_str());
}

// ---- FetchQuery ------------------------------------------------------------------------

Sample<aben_FetchQuery> to_msg(const msg::FetchQuery& in) {
  msg::validate(in);
  Sample<aben_FetchQuery> s;
  aben_FetchQuery& out = *s;
  out.request_id = dup(in.request_id);
  out.run_id = dup(in.run_id);
  out.seq = in.seq;
  out.sample_id = dup(in.sample_id);
  out.image.width = static_cast<std::uint32_t>(in.image.cols);
  out.image.height = static_cast<std::uint32_t>(in.image.rows);
  out.image.encoding = dup(std::string(msg::to_string(in.encoding)));
  const std::size_t row_bytes = static_cast<std::size_t>(in.image.cols) * 3;
  const std::size_t bytes = row_bytes * static_cast<std::size_t>(in.image.rows);
  out.image.data._buffer = alloc_array<std::uint8_t>(bytes);
  out.image.data._length = out.image.data._maximum = static_cast<std::uint32_t>(bytes);
  out.image.data._release = true;
  if (in.image.isContinuous()) {
    std::memcpy(out.image.data._buffer, in.image.data, bytes);
  } else {
    for (int y = 0; y < in.image.rows; ++y)
      std::memcpy(out.image.data._buffer + y * row_bytes, in.image.ptr(y), row_bytes);
  }
  out.target = to_raw(in.target);
  out.source = to_raw(in.source);
  fill_strings(out.references, in.references);
  out.scene_graph_json = dup(in.scene_graph_json);
  out.capture_time_ns = in.capture_time_ns;
  return s;
}

msg::FetchQuery from_msg(const aben_FetchQuery& in) {
  require_key(in.request_id, "FetchQuery.request_id");
  msg::FetchQuery q;
  q.request_id = in.request_id;
  q.run_id = str(in.run_id);
  q.seq = in.seq;
  q.sample_id = str(in.sample_id);
  const aben_Image& im = in.image;
  try {
    q.encoding = msg::parse_pixel_encoding(str(im.encoding));
  } catch (const std::invalid_argument& e) {
    fail("FetchQuery.image.encoding", e.what());
  }
  if (im.width == 0 || im.height == 0 || im.width > kMaxImageSide || im.height > kMaxImageSide)
    fail("FetchQuery.image.width", "image size " + std::to_string(im.width) + "x" +
                                       std::to_string(im.height) + " is not within 1.." +
                                       std::to_string(kMaxImageSide));
  const std::uint64_t expected = std::uint64_t{im.width} * im.height * 3;
  if (im.data._length != expected)
    fail("FetchQuery.image.data", std::to_string(im.data._length) +
                                      " bytes, expected width*height*3 = " + std::to_string(im.width) + "*" +
                                      std::to_string(im.height) + "*3 = " + std::to_string(expected));
  if (!im.data._buffer) fail("FetchQuery.image.data", "no buffer");
  q.image.create(static_cast<int>(im.height), static_cast<int>(im.width), CV_8UC3);
  std::memcpy(q.image.data, im.data._buffer, expected);
  q.target = from_raw(in.target);
  q.source = from_raw(in.source);
  q.references = read_strings(in.references, "FetchQuery.references");
  q.scene_graph_json = str(in.scene_graph_json);
  q.capture_time_ns = in.capture_time_ns;
  msg::validate(q);
  return q;
}

std::string describe(const aben_FetchQuery& in) {
  return "FetchQuery request '" + shown(in.request_id) + "'";
}

// ---- EncodedFeatures -------------------------------------------------------------------

Sample<aben_EncodedFeatures> to_msg(const msg::EncodedFeatures& in) {
  msg::validate(in);
  Sample<aben_EncodedFeatures> s;
  aben_EncodedFeatures& out = *s;
  out.request_id = dup(in.request_id);
  out.run_id = dup(in.run_id);
  out.seq = in.seq;
  out.image_width = static_cast<std::uint32_t>(in.image_width);
  out.image_height = static_cast<std::uint32_t>(in.image_height);
  out.target = to_raw(in.target);
  out.source = to_raw(in.source);
  fill_vector(out.target_feature, in.target_feature);
  fill_vector(out.source_feature, in.source_feature);
  fill_vector(out.x_rel, in.x_rel);
  fill_grids(out.scene, in.scene);
  out.backbone_id = dup(in.backbone_id);
  out.worker_id = dup(in.worker_id);
  out.encode_ms = in.encode_ms;
  out.capture_time_ns = in.capture_time_ns;
  return s;
}

msg::EncodedFeatures from_msg(const aben_EncodedFeatures& in) {
  require_key(in.request_id, "EncodedFeatures.request_id");
  msg::EncodedFeatures f;
  f.request_id = in.request_id;
  f.run_id = str(in.run_id);
  f.seq = in.seq;
  if (in.image_width > kMaxImageSide || in.image_height > kMaxImageSide)
    fail("EncodedFeatures.image_width", "image size " + std::to_string(in.image_width) + "x" +
                                            std::to_string(in.image_height) + " is too large");
  f.image_width = static_cast<int>(in.image_width);
  f.image_height = static_cast<int>(in.image_height);
  f.target = from_raw(in.target);
  f.source = from_raw(in.source);
  f.target_feature = read_vector(in.target_feature, "EncodedFeatures.target_feature");
  f.source_feature = read_vector(in.source_feature, "EncodedFeatures.source_feature");
  if (in.x_rel._length != msg::kRelationFeatureCount)
    fail("EncodedFeatures.x_rel", "has " + std::to_string(in.x_rel._length) + " values, expected " +
                                      std::to_string(msg::kRelationFeatureCount));
  f.x_rel = read_vector(in.x_rel, "EncodedFeatures.x_rel");
  f.scene = read_grids(in.scene, "EncodedFeatures.scene");
  f.backbone_id = str(in.backbone_id);
  f.worker_id = str(in.worker_id);
  f.encode_ms = in.encode_ms;
  f.capture_time_ns = in.capture_time_ns;
  msg::validate(f);
  return f;
}

std::string describe(const aben_EncodedFeatures& in) {
  return "EncodedFeatures request '" + shown(in.request_id) + "'";
}

// ---- Instruction -----------------------------------------------------------------------

Sample<aben_Instruction> to_msg(const msg::Instruction& in) {
  msg::validate(in);
  Sample<aben_Instruction> s;
  aben_Instruction& out = *s;
  out.request_id = dup(in.request_id);
  out.run_id = dup(in.run_id);
  out.seq = in.seq;
  out.text = dup(in.text);
  fill_strings(out.tokens, in.tokens);
  fill_matrix(out.linguistic_attention, in.linguistic_attention);
  fill_grids(out.visual_attention, in.visual_attention);
  out.log_prob = in.log_prob;
  out.model_id = dup(in.model_id);
  out.worker_id = dup(in.worker_id);
  out.encode_ms = in.encode_ms;
  out.decode_ms = in.decode_ms;
  out.capture_time_ns = in.capture_time_ns;
  return s;
}

msg::Instruction from_msg(const aben_Instruction& in) {
  require_key(in.request_id, "Instruction.request_id");
  msg::Instruction i;
  i.request_id = in.request_id;
  i.run_id = str(in.run_id);
  i.seq = in.seq;
  i.text = str(in.text);
  i.tokens = read_strings(in.tokens, "Instruction.tokens");
  i.linguistic_attention = read_matrix(in.linguistic_attention, "Instruction.linguistic_attention");
  i.visual_attention = read_grids(in.visual_attention, "Instruction.visual_attention");
  i.log_prob = in.log_prob;
  i.model_id = str(in.model_id);
  i.worker_id = str(in.worker_id);
  i.encode_ms = in.encode_ms;
  i.decode_ms = in.decode_ms;
  i.capture_time_ns = in.capture_time_ns;
  msg::validate(i);
  return i;
}

std::string describe(const aben_Instruction& in) {
  return "Instruction request '" + shown(in.request_id) + "'";
}

// ---- MetricReport ----------------------------------------------------------------------

Sample<aben_MetricReport> to_msg(const msg::MetricReport& in) {
  msg::validate(in);
  Sample<aben_MetricReport> s;
  aben_MetricReport& out = *s;
  out.run_id = dup(in.run_id);
  out.sample_count = in.sample_count;
  out.expected_count = in.expected_count;
  out.rejected_count = in.rejected_count;
  out.bleu_1 = in.bleu[0];
  out.bleu_2 = in.bleu[1];
  out.bleu_3 = in.bleu[2];
  out.bleu_4 = in.bleu[3];
  out.rouge_l = in.rouge_l;
  out.meteor = in.meteor;
  out.cider = in.cider;
  out.referential_available = in.referential_success.has_value();
  out.referential_success = in.referential_success.value_or(0.0);
  out.final_report = in.final_report;
  out.model_id = dup(in.model_id);
  out.report_time_ns = in.report_time_ns;
  return s;
}

msg::MetricReport from_msg(const aben_MetricReport& in) {
  require_key(in.run_id, "MetricReport.run_id");
  msg::MetricReport r;
  r.run_id = in.run_id;
  r.sample_count = in.sample_count;
  r.expected_count = in.expected_count;
  r.rejected_count = in.rejected_count;
  r.bleu = {in.bleu_1, in.bleu_2, in.bleu_3, in.bleu_4};
  r.rouge_l = in.rouge_l;
  r.meteor = in.meteor;
  r.cider = in.cider;
  if (in.referential_available) r.referential_success = in.referential_success;
  r.final_report = in.final_report;
  r.model_id = str(in.model_id);
  r.report_time_ns = in.report_time_ns;
  msg::validate(r);
  return r;
}

std::string describe(const aben_MetricReport& in) { return "MetricReport run '" + shown(in.run_id) + "'"; }

// ---- ComponentStatus -------------------------------------------------------------------

Sample<aben_ComponentStatus> to_msg(const msg::ComponentStatus& in) {
  msg::validate(in);
  Sample<aben_ComponentStatus> s;
  aben_ComponentStatus& out = *s;
  out.kind = static_cast<aben_ComponentKind>(in.kind);
  out.instance_id = dup(in.instance_id);
  out.host = dup(in.host);
  out.pid = in.pid;
  out.state = static_cast<aben_ComponentState>(in.state);
  out.processed_count = in.processed_count;
  out.rejected_count = in.rejected_count;
  out.queue_length = in.queue_length;
  out.mean_latency_ms = in.mean_latency_ms;
  out.last_error = dup(in.last_error);
  out.status_time_ns = in.status_time_ns;
  return s;
}

msg::ComponentStatus from_msg(const aben_ComponentStatus& in) {
  require_key(in.instance_id, "ComponentStatus.instance_id");
  if (raw_value(in.kind) < aben_COMPONENT_OTHER || raw_value(in.kind) > aben_COMPONENT_GATEWAY)
    fail("ComponentStatus.kind", "unknown component kind " + std::to_string(raw_value(in.kind)));
  if (raw_value(in.state) < aben_STATE_STARTING || raw_value(in.state) > aben_STATE_FAILED)
    fail("ComponentStatus.state", "unknown state " + std::to_string(raw_value(in.state)));
  msg::ComponentStatus s;
  s.kind = static_cast<msg::ComponentKind>(in.kind);
  s.instance_id = in.instance_id;
  s.host = str(in.host);
  s.pid = in.pid;
  s.state = static_cast<msg::ComponentState>(in.state);
  s.processed_count = in.processed_count;
  s.rejected_count = in.rejected_count;
  s.queue_length = in.queue_length;
  s.mean_latency_ms = in.mean_latency_ms;
  s.last_error = str(in.last_error);
  s.status_time_ns = in.status_time_ns;
  msg::validate(s);
  return s;
}

std::string describe(const aben_ComponentStatus& in) {
  return "ComponentStatus instance '" + shown(in.instance_id) + "'";
}

// ---- RunControl ------------------------------------------------------------------------

Sample<aben_RunControl> to_msg(const msg::RunControl& in) {
  msg::validate(in);
  Sample<aben_RunControl> s;
  aben_RunControl& out = *s;
  out.run_id = dup(in.run_id);
  out.kind = in.kind == msg::RunControlKind::kEnd ? aben_RUN_END : aben_RUN_START;
  out.query_count = in.query_count;
  out.description = dup(in.description);
  out.time_ns = in.time_ns;
  return s;
}

msg::RunControl from_msg(const aben_RunControl& in) {
  require_key(in.run_id, "RunControl.run_id");
  if (raw_value(in.kind) != aben_RUN_START && raw_value(in.kind) != aben_RUN_END)
    fail("RunControl.kind", "unknown kind " + std::to_string(raw_value(in.kind)));
  msg::RunControl r;
  r.run_id = in.run_id;
  r.kind = in.kind == aben_RUN_END ? msg::RunControlKind::kEnd : msg::RunControlKind::kStart;
  r.query_count = in.query_count;
  r.description = str(in.description);
  r.time_ns = in.time_ns;
  msg::validate(r);
  return r;
}

std::string describe(const aben_RunControl& in) { return "RunControl run '" + shown(in.run_id) + "'"; }

}  // namespace aben::dds

namespace aben::dds {
// The C++ enums mirror the IDL enums value for value.
static_assert(static_cast<int>(msg::ComponentKind::kOther) == aben_COMPONENT_OTHER);
static_assert(static_cast<int>(msg::ComponentKind::kCapture) == aben_COMPONENT_CAPTURE);
static_assert(static_cast<int>(msg::ComponentKind::kEncoder) == aben_COMPONENT_ENCODER);
static_assert(static_cast<int>(msg::ComponentKind::kDecoder) == aben_COMPONENT_DECODER);
static_assert(static_cast<int>(msg::ComponentKind::kMetrics) == aben_COMPONENT_METRICS);
static_assert(static_cast<int>(msg::ComponentKind::kInspect) == aben_COMPONENT_INSPECT);
static_assert(static_cast<int>(msg::ComponentKind::kDemo) == aben_COMPONENT_DEMO);
static_assert(static_cast<int>(msg::ComponentKind::kGateway) == aben_COMPONENT_GATEWAY);
static_assert(static_cast<int>(msg::ComponentState::kStarting) == aben_STATE_STARTING);
static_assert(static_cast<int>(msg::ComponentState::kRunning) == aben_STATE_RUNNING);
static_assert(static_cast<int>(msg::ComponentState::kIdle) == aben_STATE_IDLE);
static_assert(static_cast<int>(msg::ComponentState::kDraining) == aben_STATE_DRAINING);
static_assert(static_cast<int>(msg::ComponentState::kStopped) == aben_STATE_STOPPED);
static_assert(static_cast<int>(msg::ComponentState::kFailed) == aben_STATE_FAILED);
}  // namespace aben::dds
