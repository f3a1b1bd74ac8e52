#include "inspect/ros_json.hpp"

#include "aben/util/hash.hpp"

namespace aben::inspect {
namespace {

using json = nlohmann::json;

json header_json(const msg::ros::Header& h) {
  return json{{"stamp", {{"sec", h.stamp.sec}, {"nanosec", h.stamp.nanosec}}}, {"frame_id", h.frame_id}};
}

json roi_json(const msg::ros::RegionOfInterest& r) {
  return json{{"x_offset", r.x_offset},
              {"y_offset", r.y_offset},
              {"height", r.height},
              {"width", r.width},
              {"do_rectify", r.do_rectify}};
}

}  // namespace

std::int64_t stamp_ns(const msg::ros::Header& h) {
  return static_cast<std::int64_t>(h.stamp.sec) * 1'000'000'000 + h.stamp.nanosec;
}

json to_json(const msg::ros::FetchQuery& m, component::JsonDetail d) {
  const auto& im = m.image;
  json image{{"header", header_json(im.header)},
             {"height", im.height},
             {"width", im.width},
             {"encoding", im.encoding},
             {"is_bigendian", im.is_bigendian},
             {"step", im.step}};
  if (d == component::JsonDetail::kSummary) {
    image["bytes"] = im.data.size();
    image["fnv1a"] = im.data.empty() ? 0 : util::fnv1a64(im.data.data(), im.data.size());
  } else {
    image["data"] = component::base64_encode(im.data.data(), im.data.size());
  }
  return json{{"header", header_json(m.header)},
              {"query_id", m.query_id},
              {"image", image},
              {"target", roi_json(m.target)},
              {"source", roi_json(m.source)}};
}

json to_json(const msg::ros::FetchInstruction& m, component::JsonDetail) {
  return json{{"header", header_json(m.header)},
              {"query_id", m.query_id},
              {"instruction", m.instruction},
              {"log_probability", m.log_probability},
              {"model_id", m.model_id}};
}

json to_json(const msg::ros::DiagnosticArray& m, component::JsonDetail) {
  json status = json::array();
  for (const auto& s : m.status) {
    json values = json::array();
    for (const auto& kv : s.values) values.push_back({{"key", kv.key}, {"value", kv.value}});
    status.push_back({{"level", static_cast<int>(s.level)},
                      {"name", s.name},
                      {"message", s.message},
                      {"hardware_id", s.hardware_id},
                      {"values", values}});
  }
  return json{{"header", header_json(m.header)}, {"status", status}};
}

}  // namespace aben::inspect
