#include "component/msg_json.hpp"

#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "aben/util/hash.hpp"

namespace aben::component {
namespace {

using json = nlohmann::json;

json box_json(const Box& b) { return json::array({b.x, b.y, b.w, b.h}); }

Box box_from(const json& j, const std::string& field) {
  if (!j.is_array() || j.size() != 4) throw std::invalid_argument(field + ": expected [x, y, w, h]");
  return Box{j[0].get<float>(), j[1].get<float>(), j[2].get<float>(), j[3].get<float>()};
}

template <typename Derived>
json stats_json(const Eigen::DenseBase<Derived>& m) {
  json j{{"shape", json::array({m.rows(), m.cols()})}};
  if (m.size() > 0) {
    j["min"] = m.minCoeff();
    j["max"] = m.maxCoeff();
    j["mean"] = m.mean();
  }
  return j;
}

json vector_json(const Eigen::VectorXf& v, JsonDetail d) {
  if (d == JsonDetail::kSummary) return stats_json(v);
  return json(std::vector<float>(v.data(), v.data() + v.size()));
}

Eigen::VectorXf vector_from(const json& j, const std::string& field) {
  if (!j.is_array()) throw std::invalid_argument(field + ": expected an array of numbers");
  Eigen::VectorXf v(static_cast<Eigen::Index>(j.size()));
  for (std::size_t i = 0; i < j.size(); ++i) v[static_cast<Eigen::Index>(i)] = j[i].get<float>();
  return v;
}

// Row-major data of a (rows, cols) matrix.
json matrix_json(const Eigen::MatrixXf& m, JsonDetail d) {
  if (d == JsonDetail::kSummary) return stats_json(m);
  std::vector<float> data;
  data.reserve(static_cast<std::size_t>(m.size()));
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index c = 0; c < m.cols(); ++c) data.push_back(m(r, c));
  return json{{"rows", m.rows()}, {"cols", m.cols()}, {"data", data}};
}

Eigen::MatrixXf matrix_from(const json& j, const std::string& field) {
  const auto rows = j.at("rows").get<Eigen::Index>(), cols = j.at("cols").get<Eigen::Index>();
  const auto& data = j.at("data");
  if (rows < 0 || cols < 0 || data.size() != static_cast<std::size_t>(rows * cols))
    throw std::invalid_argument(field + ": data has " + std::to_string(data.size()) +
                                " values, expected rows*cols");
  Eigen::MatrixXf m(rows, cols);
  std::size_t k = 0;
  for (Eigen::Index r = 0; r < rows; ++r)
    for (Eigen::Index c = 0; c < cols; ++c) m(r, c) = data[k++].get<float>();
  return m;
}

json grids_json(const msg::GridMaps& g, JsonDetail d) {
  json j = matrix_json(g.values, d);
  j["height"] = g.height;
  j["width"] = g.width;
  if (d == JsonDetail::kSummary) j["maps"] = g.maps();
  return j;
}

msg::GridMaps grids_from(const json& j, const std::string& field) {
  msg::GridMaps g;
  g.height = j.at("height").get<int>();
  g.width = j.at("width").get<int>();
  g.values = matrix_from(j, field);
  return g;
}

template <typename F>
auto named(const char* type, F&& f) {
  try {
    return f();
  } catch (const json::exception& e) {
    throw std::invalid_argument(std::string(type) + ": " + e.what());
  }
}

}  // namespace

std::string base64_encode(const unsigned char* data, std::size_t size) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < size; i += 3) {
    const std::uint32_t v = (data[i] << 16) | (data[i + 1] << 8) | data[i + 2];
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (i < size) {
    std::uint32_t v = data[i] << 16;
    if (i + 1 < size) v |= data[i + 1] << 8;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < size ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string base64_decode(std::string_view text) {
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  if (text.size() % 4 != 0)
    throw std::invalid_argument("base64: length " + std::to_string(text.size()) + " is not a multiple of 4");
  std::string out;
  out.reserve(text.size() / 4 * 3);
  for (std::size_t i = 0; i < text.size(); i += 4) {
    int v[4];
    int pad = 0;
    for (int k = 0; k < 4; ++k) {
      const char c = text[i + k];
      if (c == '=' && i + 4 == text.size() && k >= 2) {
        v[k] = 0;
        ++pad;
      } else {
        v[k] = value(c);
        if (v[k] < 0 || pad) throw std::invalid_argument("base64: bad character at " + std::to_string(i + k));
      }
    }
    const std::uint32_t w = (v[0] << 18) | (v[1] << 12) | (v[2] << 6) | v[3];
    out += static_cast<char>((w >> 16) & 255);
    if (pad < 2) out += static_cast<char>((w >> 8) & 255);
    if (pad < 1) out += static_cast<char>(w & 255);
  }
  return out;
}

json to_json(const msg::FetchQuery& m, JsonDetail d) {
  const std::size_t bytes = m.image.total() * m.image.elemSize();
  cv::Mat img = m.image.isContinuous() ? m.image : m.image.clone();
  json image{{"width", m.image.cols},
             {"height", m.image.rows},
             {"encoding", std::string(msg::to_string(m.encoding))}};
  if (d == JsonDetail::kSummary) {
    image["bytes"] = bytes;
    image["fnv1a"] = img.empty() ? 0 : util::fnv1a64(img.data, bytes);
  } else {
    image["data"] = img.empty() ? std::string() : base64_encode(img.data, bytes);
  }
  json j{{"request_id", m.request_id},
         {"run_id", m.run_id},
         {"seq", m.seq},
         {"sample_id", m.sample_id},
         {"image", image},
         {"target", box_json(m.target)},
         {"source", box_json(m.source)},
         {"references", m.references},
         {"capture_time_ns", m.capture_time_ns}};
  if (d == JsonDetail::kSummary)
    j["scene_graph_json"] =
        m.scene_graph_json.empty() ? "" : std::to_string(m.scene_graph_json.size()) + " bytes";
  else
    j["scene_graph_json"] = m.scene_graph_json;
  return j;
}

json to_json(const msg::EncodedFeatures& m, JsonDetail d) {
  return json{{"request_id", m.request_id},
              {"run_id", m.run_id},
              {"seq", m.seq},
              {"image_width", m.image_width},
              {"image_height", m.image_height},
              {"target", box_json(m.target)},
              {"source", box_json(m.source)},
              {"target_feature", vector_json(m.target_feature, d)},
              {"source_feature", vector_json(m.source_feature, d)},
              {"x_rel", vector_json(m.x_rel, JsonDetail::kFull)},
              {"scene", grids_json(m.scene, d)},
              {"backbone_id", m.backbone_id},
              {"worker_id", m.worker_id},
              {"encode_ms", m.encode_ms},
              {"capture_time_ns", m.capture_time_ns}};
}

json to_json(const msg::Instruction& m, JsonDetail d) {
  return json{{"request_id", m.request_id},
              {"run_id", m.run_id},
              {"seq", m.seq},
              {"text", m.text},
              {"tokens", m.tokens},
              {"linguistic_attention", matrix_json(m.linguistic_attention, d)},
              {"visual_attention", grids_json(m.visual_attention, d)},
              {"log_prob", m.log_prob},
              {"model_id", m.model_id},
              {"worker_id", m.worker_id},
              {"encode_ms", m.encode_ms},
              {"decode_ms", m.decode_ms},
              {"capture_time_ns", m.capture_time_ns}};
}

json to_json(const msg::MetricReport& m, JsonDetail) {
  json j{{"run_id", m.run_id},
         {"sample_count", m.sample_count},
         {"expected_count", m.expected_count},
         {"rejected_count", m.rejected_count},
         {"Bleu_1", m.bleu[0]},
         {"Bleu_2", m.bleu[1]},
         {"Bleu_3", m.bleu[2]},
         {"Bleu_4", m.bleu[3]},
         {"METEOR", m.meteor},
         {"ROUGE_L", m.rouge_l},
         {"CIDEr", m.cider},
         {"final_report", m.final_report},
         {"model_id", m.model_id},
         {"report_time_ns", m.report_time_ns}};
  j["referential_success"] = m.referential_success ? json(*m.referential_success) : json(nullptr);
  return j;
}

json to_json(const msg::ComponentStatus& m, JsonDetail) {
  return json{{"kind", std::string(msg::to_string(m.kind))},
              {"instance_id", m.instance_id},
              {"host", m.host},
              {"pid", m.pid},
              {"state", std::string(msg::to_string(m.state))},
              {"processed_count", m.processed_count},
              {"rejected_count", m.rejected_count},
              {"queue_length", m.queue_length},
              {"mean_latency_ms", m.mean_latency_ms},
              {"last_error", m.last_error},
              {"status_time_ns", m.status_time_ns}};
}

json to_json(const msg::RunControl& m, JsonDetail) {
  return json{{"run_id", m.run_id},
              {"kind", m.kind == msg::RunControlKind::kEnd ? "end" : "start"},
              {"query_count", m.query_count},
              {"description", m.description},
              {"time_ns", m.time_ns}};
}

template <>
msg::FetchQuery from_json<msg::FetchQuery>(const json& j) {
  return named("FetchQuery", [&] {
    msg::FetchQuery m;
    m.request_id = j.at("request_id").get<std::string>();
    m.run_id = j.at("run_id").get<std::string>();
    m.seq = j.at("seq").get<std::uint64_t>();
    m.sample_id = j.at("sample_id").get<std::string>();
    const auto& im = j.at("image");
    m.encoding = msg::parse_pixel_encoding(im.at("encoding").get<std::string>());
    const int w = im.at("width").get<int>(), h = im.at("height").get<int>();
    const std::string bytes = base64_decode(im.at("data").get<std::string>());
    if (w <= 0 || h <= 0 || bytes.size() != static_cast<std::size_t>(w) * h * 3)
      throw std::invalid_argument("FetchQuery.image.data: " + std::to_string(bytes.size()) + " bytes for " +
                                  std::to_string(w) + "x" + std::to_string(h) + "x3");
    m.image.create(h, w, CV_8UC3);
    std::memcpy(m.image.data, bytes.data(), bytes.size());
    m.target = box_from(j.at("target"), "FetchQuery.target");
    m.source = box_from(j.at("source"), "FetchQuery.source");
    m.references = j.at("references").get<std::vector<std::string>>();
    m.scene_graph_json = j.at("scene_graph_json").get<std::string>();
    m.capture_time_ns = j.at("capture_time_ns").get<std::int64_t>();
    return m;
  });
}

template <>
msg::EncodedFeatures from_json<msg::EncodedFeatures>(const json& j) {
  return named("EncodedFeatures", [&] {
    msg::EncodedFeatures m;
    m.request_id = j.at("request_id").get<std::string>();
    m.run_id = j.at("run_id").get<std::string>();
    m.seq = j.at("seq").get<std::uint64_t>();
    m.image_width = j.at("image_width").get<int>();
    m.image_height = j.at("image_height").get<int>();
    m.target = box_from(j.at("target"), "EncodedFeatures.target");
    m.source = box_from(j.at("source"), "EncodedFeatures.source");
    m.target_feature = vector_from(j.at("target_feature"), "EncodedFeatures.target_feature");
    m.source_feature = vector_from(j.at("source_feature"), "EncodedFeatures.source_feature");
    m.x_rel = vector_from(j.at("x_rel"), "EncodedFeatures.x_rel");
    m.scene = grids_from(j.at("scene"), "EncodedFeatures.scene");
    m.backbone_id = j.at("backbone_id").get<std::string>();
    m.worker_id = j.at("worker_id").get<std::string>();
    m.encode_ms = j.at("encode_ms").get<double>();
    m.capture_time_ns = j.at("capture_time_ns").get<std::int64_t>();
    return m;
  });
}

template <>
msg::Instruction from_json<msg::Instruction>(const json& j) {
  return named("Instruction", [&] {
    msg::Instruction m;
    m.request_id = j.at("request_id").get<std::string>();
    m.run_id = j.at("run_id").get<std::string>();
    m.seq = j.at("seq").get<std::uint64_t>();
    m.text = j.at("text").get<std::string>();
    m.tokens = j.at("tokens").get<std::vector<std::string>>();
    m.linguistic_attention = matrix_from(j.at("linguistic_attention"), "Instruction.linguistic_attention");
    m.visual_attention = grids_from(j.at("visual_attention"), "Instruction.visual_attention");
    m.log_prob = j.at("log_prob").get<float>();
    m.model_id = j.at("model_id").get<std::string>();
    m.worker_id = j.at("worker_id").get<std::string>();
    m.encode_ms = j.at("encode_ms").get<double>();
    m.decode_ms = j.at("decode_ms").get<double>();
    m.capture_time_ns = j.at("capture_time_ns").get<std::int64_t>();
    return m;
  });
}

template <>
msg::MetricReport from_json<msg::MetricReport>(const json& j) {
  return named("MetricReport", [&] {
    msg::MetricReport m;
    m.run_id = j.at("run_id").get<std::string>();
    m.sample_count = j.at("sample_count").get<std::uint32_t>();
    m.expected_count = j.at("expected_count").get<std::uint32_t>();
    m.rejected_count = j.at("rejected_count").get<std::uint32_t>();
    m.bleu = {j.at("Bleu_1").get<double>(), j.at("Bleu_2").get<double>(), j.at("Bleu_3").get<double>(),
              j.at("Bleu_4").get<double>()};
    m.meteor = j.at("METEOR").get<double>();
    m.rouge_l = j.at("ROUGE_L").get<double>();
    m.cider = j.at("CIDEr").get<double>();
    if (!j.at("referential_success").is_null())
      m.referential_success = j.at("referential_success").get<double>();
    m.final_report = j.at("final_report").get<bool>();
    m.model_id = j.at("model_id").get<std::string>();
    m.report_time_ns = j.at("report_time_ns").get<std::int64_t>();
    return m;
  });
}

namespace {
template <typename E>
E enum_from(const std::string& name, int count, const char* field) {
  for (int i = 0; i < count; ++i)
    if (msg::to_string(static_cast<E>(i)) == name) return static_cast<E>(i);
  throw std::invalid_argument(std::string(field) + ": unknown value '" + name + "'");
}
}  // namespace

template <>
msg::ComponentStatus from_json<msg::ComponentStatus>(const json& j) {
  return named("ComponentStatus", [&] {
    msg::ComponentStatus m;
    m.kind = enum_from<msg::ComponentKind>(j.at("kind").get<std::string>(), 7, "ComponentStatus.kind");
    m.instance_id = j.at("instance_id").get<std::string>();
    m.host = j.at("host").get<std::string>();
    m.pid = j.at("pid").get<std::int32_t>();
    m.state = enum_from<msg::ComponentState>(j.at("state").get<std::string>(), 6, "ComponentStatus.state");
    m.processed_count = j.at("processed_count").get<std::uint64_t>();
    m.rejected_count = j.at("rejected_count").get<std::uint64_t>();
    m.queue_length = j.at("queue_length").get<std::uint32_t>();
    m.mean_latency_ms = j.at("mean_latency_ms").get<double>();
    m.last_error = j.at("last_error").get<std::string>();
    m.status_time_ns = j.at("status_time_ns").get<std::int64_t>();
    return m;
  });
}

template <>
msg::RunControl from_json<msg::RunControl>(const json& j) {
  return named("RunControl", [&] {
    msg::RunControl m;
    m.run_id = j.at("run_id").get<std::string>();
    const auto kind = j.at("kind").get<std::string>();
    if (kind != "start" && kind != "end")
      throw std::invalid_argument("RunControl.kind: unknown value '" + kind + "'");
    m.kind = kind == "end" ? msg::RunControlKind::kEnd : msg::RunControlKind::kStart;
    m.query_count = j.at("query_count").get<std::uint32_t>();
    m.description = j.at("description").get<std::string>();
    m.time_ns = j.at("time_ns").get<std::int64_t>();
    return m;
  });
}

}  // namespace aben::component
