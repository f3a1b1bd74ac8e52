// The converters of the ROS 2 face (convert.hpp): structure and bounds only. A peer's sample
// may hold any lengths; nothing here trusts them beyond msg::bounds.
#include <cstring>
#include <stdexcept>
#include <string>

#include "aben/dds/convert.hpp"
#include "aben/msg/bounds.hpp"
#include "aben/util/log.hpp"

namespace aben::dds {
namespace {

// An image of at most 8192 x 8192 pixels, 4 bytes each.
constexpr std::size_t kMaxImageBytes = std::size_t{1} << 28;
constexpr std::size_t kMaxDiagnosticEntries = 1024;

[[noreturn]] void fail(const std::string& field, const std::string& what) {
  throw std::invalid_argument(field + ": " + what);
}

std::string read_string(const char* s, const std::string& field, std::size_t bound) {
  if (!s) return {};
  const std::size_t n = strnlen(s, bound + 1);
  if (n > bound) fail(field, "longer than " + std::to_string(bound) + " bytes");
  return std::string(s, n);
}

char* dup(const std::string& s) { return dds_string_dup(s.c_str()); }

template <typename T>
T* alloc_array(std::size_t n) {
  return n == 0 ? nullptr : static_cast<T*>(dds_alloc(n * sizeof(T)));
}

template <typename Seq>
void require_buffer(const Seq& seq, const std::string& field, std::size_t bound) {
  if (seq._length > bound)
    fail(field, std::to_string(seq._length) + " elements, more than " + std::to_string(bound));
  if (seq._length > 0 && !seq._buffer)
    fail(field, "length " + std::to_string(seq._length) + " with no buffer");
}

void fill_header(std_msgs_msg_dds__Header_& out, const msg::ros::Header& in) {
  out.stamp.sec = in.stamp.sec;
  out.stamp.nanosec = in.stamp.nanosec;
  out.frame_id = dup(in.frame_id);
}

msg::ros::Header read_header(const std_msgs_msg_dds__Header_& in, const std::string& field) {
  msg::ros::Header h;
  h.stamp.sec = in.stamp.sec;
  h.stamp.nanosec = in.stamp.nanosec;
  h.frame_id = read_string(in.frame_id, field + ".frame_id", msg::bounds::kId);
  return h;
}

sensor_msgs_msg_dds__RegionOfInterest_ to_raw(const msg::ros::RegionOfInterest& r) {
  return {r.x_offset, r.y_offset, r.height, r.width, r.do_rectify};
}

msg::ros::RegionOfInterest from_raw(const sensor_msgs_msg_dds__RegionOfInterest_& r) {
  return {r.x_offset, r.y_offset, r.height, r.width, r.do_rectify};
}

std::string shown(const char* s) { return log::clip(s ? std::string(s, strnlen(s, 4096)) : std::string()); }

}  // namespace

// ---- FetchQuery ------------------------------------------------------------------------

Sample<aben_msgs_msg_dds__FetchQuery_> to_msg(const msg::ros::FetchQuery& in) {
  Sample<aben_msgs_msg_dds__FetchQuery_> s;
  auto& out = *s;
  fill_header(out.header, in.header);
  out.query_id = dup(in.query_id);
  auto& im = out.image;
  fill_header(im.header, in.image.header);
  im.height = in.image.height;
  im.width = in.image.width;
  im.encoding = dup(in.image.encoding);
  im.is_bigendian = in.image.is_bigendian;
  im.step = in.image.step;
  set_bytes(im.data, in.image.data.data(), in.image.data.size());
  out.target = to_raw(in.target);
  out.source = to_raw(in.source);
  return s;
}

msg::ros::FetchQuery from_msg(const aben_msgs_msg_dds__FetchQuery_& in) {
  msg::ros::FetchQuery q;
  q.header = read_header(in.header, "FetchQuery.header");
  q.query_id = read_string(in.query_id, "FetchQuery.query_id", msg::bounds::kId);
  const auto& im = in.image;
  q.image.header = read_header(im.header, "FetchQuery.image.header");
  q.image.height = im.height;
  q.image.width = im.width;
  q.image.encoding = read_string(im.encoding, "FetchQuery.image.encoding", msg::bounds::kId);
  q.image.is_bigendian = im.is_bigendian;
  q.image.step = im.step;
  require_buffer(im.data, "FetchQuery.image.data", kMaxImageBytes);
  q.image.data.assign(im.data._buffer, im.data._buffer + im.data._length);
  q.target = from_raw(in.target);
  q.source = from_raw(in.source);
  return q;
}

std::string describe(const aben_msgs_msg_dds__FetchQuery_& in) {
  return "FetchQuery query_id '" + shown(in.query_id) + "'";
}

// ---- FetchInstruction ------------------------------------------------------------------

Sample<aben_msgs_msg_dds__FetchInstruction_> to_msg(const msg::ros::FetchInstruction& in) {
  Sample<aben_msgs_msg_dds__FetchInstruction_> s;
  auto& out = *s;
  fill_header(out.header, in.header);
  out.query_id = dup(in.query_id);
  out.instruction = dup(in.instruction);
  out.log_probability = in.log_probability;
  out.model_id = dup(in.model_id);
  return s;
}

msg::ros::FetchInstruction from_msg(const aben_msgs_msg_dds__FetchInstruction_& in) {
  msg::ros::FetchInstruction i;
  i.header = read_header(in.header, "FetchInstruction.header");
  i.query_id = read_string(in.query_id, "FetchInstruction.query_id", msg::bounds::kId);
  i.instruction = read_string(in.instruction, "FetchInstruction.instruction", msg::bounds::kText);
  i.log_probability = in.log_probability;
  i.model_id = read_string(in.model_id, "FetchInstruction.model_id", msg::bounds::kId);
  return i;
}

std::string describe(const aben_msgs_msg_dds__FetchInstruction_& in) {
  return "FetchInstruction query_id '" + shown(in.query_id) + "'";
}

// ---- DiagnosticArray -------------------------------------------------------------------

Sample<diagnostic_msgs_msg_dds__DiagnosticArray_> to_msg(const msg::ros::DiagnosticArray& in) {
  Sample<diagnostic_msgs_msg_dds__DiagnosticArray_> s;
  auto& out = *s;
  fill_header(out.header, in.header);
  auto& seq = out.status;
  seq._buffer = alloc_array<diagnostic_msgs_msg_dds__DiagnosticStatus_>(in.status.size());
  seq._maximum = static_cast<std::uint32_t>(in.status.size());
  seq._release = true;
  for (std::size_t i = 0; i < in.status.size(); ++i) {
    const auto& st = in.status[i];
    auto& o = seq._buffer[i];
    std::memset(&o, 0, sizeof o);
    seq._length = static_cast<std::uint32_t>(i + 1);  // what dds_sample_free releases
    o.level = static_cast<std::uint8_t>(st.level);
    o.name = dup(st.name);
    o.message = dup(st.message);
    o.hardware_id = dup(st.hardware_id);
    o.values._buffer = alloc_array<diagnostic_msgs_msg_dds__KeyValue_>(st.values.size());
    o.values._maximum = static_cast<std::uint32_t>(st.values.size());
    o.values._release = true;
    for (std::size_t k = 0; k < st.values.size(); ++k) {
      o.values._buffer[k].key = dup(st.values[k].key);
      o.values._buffer[k].value = dup(st.values[k].value);
      o.values._length = static_cast<std::uint32_t>(k + 1);
    }
  }
  return s;
}

msg::ros::DiagnosticArray from_msg(const diagnostic_msgs_msg_dds__DiagnosticArray_& in) {
  msg::ros::DiagnosticArray a;
  a.header = read_header(in.header, "DiagnosticArray.header");
  require_buffer(in.status, "DiagnosticArray.status", kMaxDiagnosticEntries);
  for (std::uint32_t i = 0; i < in.status._length; ++i) {
    const auto& st = in.status._buffer[i];
    const std::string field = "DiagnosticArray.status[" + std::to_string(i) + "]";
    if (st.level > static_cast<std::uint8_t>(msg::ros::DiagnosticLevel::kStale))
      fail(field + ".level", std::to_string(st.level) + " is not OK, WARN, ERROR or STALE (0..3)");
    msg::ros::DiagnosticStatus s;
    s.level = static_cast<msg::ros::DiagnosticLevel>(st.level);
    s.name = read_string(st.name, field + ".name", msg::bounds::kText);
    s.message = read_string(st.message, field + ".message", msg::bounds::kText);
    s.hardware_id = read_string(st.hardware_id, field + ".hardware_id", msg::bounds::kText);
    require_buffer(st.values, field + ".values", kMaxDiagnosticEntries);
    for (std::uint32_t k = 0; k < st.values._length; ++k) {
      const std::string kv = field + ".values[" + std::to_string(k) + "]";
      s.values.push_back({read_string(st.values._buffer[k].key, kv + ".key", msg::bounds::kText),
                          read_string(st.values._buffer[k].value, kv + ".value", msg::bounds::kText)});
    }
    a.status.push_back(std::move(s));
  }
  return a;
}

std::string describe(const diagnostic_msgs_msg_dds__DiagnosticArray_& in) {
  return "DiagnosticArray of " + std::to_string(in.status._length) + " status entries";
}

}  // namespace aben::dds
