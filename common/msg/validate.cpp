#include <cctype>
#include <cmath>
#include <stdexcept>
#include <string>

#include "aben/msg/bounds.hpp"
#include "aben/msg/messages.hpp"
#include "aben/msg/run_id.hpp"
#include "aben/util/enum_names.hpp"

namespace aben::msg {
namespace {

[[noreturn]] void fail(const std::string& field, const std::string& what) {
  throw std::invalid_argument(field + ": " + what);
}

void require_non_empty(const std::string& value, const char* field) {
  if (value.empty()) fail(field, "must not be empty");
}

void require_at_most(std::size_t size, std::size_t bound, const char* field, const char* unit) {
  if (size > bound)
    fail(field,
         "has " + std::to_string(size) + " " + unit + ", at most " + std::to_string(bound) + " allowed");
}
void require_id(const std::string& value, const char* field) {
  require_at_most(value.size(), bounds::kId, field, "bytes");
}
void require_text(const std::string& value, const char* field) {
  require_at_most(value.size(), bounds::kText, field, "bytes");
}

template <typename Derived>
void require_finite(const Eigen::DenseBase<Derived>& m, const char* field) {
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      if (!std::isfinite(m(i, j)))
        fail(field, "non-finite value " + std::to_string(m(i, j)) + " at (" + std::to_string(i) + ", " +
                        std::to_string(j) + ")");
}

void require_finite_non_negative(double v, const char* field) {
  if (!std::isfinite(v) || v < 0) fail(field, "must be finite and >= 0, got " + std::to_string(v));
}

}  // namespace

void validate_run_id(std::string_view run_id, const char* field) {
  std::string shown(1, '\'');  // appended, not "'" + ...: GCC 12 warns falsely (-Wrestrict)
  shown.append(run_id.substr(0, 40)).append(run_id.size() > 40 ? "...'" : "'");
  if (run_id.empty()) fail(field, "must not be empty");
  if (run_id.size() > kMaxRunIdLength)
    fail(field, "has " + std::to_string(run_id.size()) + " characters, at most " +
                    std::to_string(kMaxRunIdLength) + " allowed (" + shown + ")");
  for (const char c : run_id)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-'))
      fail(field, shown + " holds a character outside [A-Za-z0-9._-]");
  if (run_id == "." || run_id == "..") fail(field, shown + " is not a run id");
}

std::string_view to_string(PixelEncoding e) { return e == PixelEncoding::kBgr8 ? "bgr8" : "rgb8"; }

PixelEncoding parse_pixel_encoding(std::string_view name) {
  if (name == "rgb8") return PixelEncoding::kRgb8;
  if (name == "bgr8") return PixelEncoding::kBgr8;
  throw std::invalid_argument("unknown pixel encoding '" + std::string(name) + "' (expected rgb8 or bgr8)");
}

std::string_view to_string(ComponentKind k) {
  static constexpr const char* kNames[] = {"other",   "capture", "encoder", "decoder",
                                           "metrics", "inspect", "demo",    "gateway"};
  static_assert(std::size(kNames) == static_cast<std::size_t>(ComponentKind::kGateway) + 1);
  return util::enum_name(k, kNames, "other");
}

std::string_view to_string(ComponentState s) {
  static constexpr const char* kNames[] = {"starting", "running", "idle", "draining", "stopped", "failed"};
  static_assert(std::size(kNames) == static_cast<std::size_t>(ComponentState::kFailed) + 1);
  return util::enum_name(s, kNames, "failed");
}

void validate(const GridMaps& g, const char* field) {
  require_at_most(static_cast<std::size_t>(g.values.size()), bounds::kGridValues, field, "values");
  if (g.height < 0 || g.width < 0)
    fail(field, "negative grid size " + std::to_string(g.height) + "x" + std::to_string(g.width));
  if (g.values.rows() == 0) return;
  if (g.values.cols() != static_cast<Eigen::Index>(g.height) * g.width)
    fail(field, "values have " + std::to_string(g.values.cols()) + " columns, expected height*width = " +
                    std::to_string(g.height) + "*" + std::to_string(g.width));
  require_finite(g.values, field);
}

void validate(const FetchQuery& q) {
  require_non_empty(q.request_id, "FetchQuery.request_id");
  require_id(q.request_id, "FetchQuery.request_id");
  validate_run_id(q.run_id, "FetchQuery.run_id");
  require_id(q.sample_id, "FetchQuery.sample_id");
  require_at_most(q.references.size(), bounds::kReferences, "FetchQuery.references", "items");
  for (const std::string& r : q.references) require_text(r, "FetchQuery.references[]");
  require_at_most(q.scene_graph_json.size(), bounds::kSceneGraph, "FetchQuery.scene_graph_json", "bytes");
  if (q.image.empty()) fail("FetchQuery.image", "is empty");
  if (q.image.type() != CV_8UC3 || q.image.dims != 2)
    fail("FetchQuery.image", "must be a 2-D CV_8UC3 image, got type " + std::to_string(q.image.type()) +
                                 " with " + std::to_string(q.image.channels()) + " channels");
  validate_box(q.target, q.image.cols, q.image.rows, "FetchQuery.target");
  validate_box(q.source, q.image.cols, q.image.rows, "FetchQuery.source");
}

void validate(const EncodedFeatures& f) {
  require_non_empty(f.request_id, "EncodedFeatures.request_id");
  require_id(f.request_id, "EncodedFeatures.request_id");
  validate_run_id(f.run_id, "EncodedFeatures.run_id");
  require_id(f.backbone_id, "EncodedFeatures.backbone_id");
  require_id(f.worker_id, "EncodedFeatures.worker_id");
  require_at_most(static_cast<std::size_t>(f.target_feature.size()), bounds::kFeature,
                  "EncodedFeatures.target_feature", "values");
  require_at_most(static_cast<std::size_t>(f.source_feature.size()), bounds::kFeature,
                  "EncodedFeatures.source_feature", "values");
  if (f.image_width <= 0 || f.image_height <= 0)
    fail("EncodedFeatures.image_width", "image size must be positive, got " + std::to_string(f.image_width) +
                                            "x" + std::to_string(f.image_height));
  validate_box(f.target, f.image_width, f.image_height, "EncodedFeatures.target");
  validate_box(f.source, f.image_width, f.image_height, "EncodedFeatures.source");
  if (f.x_rel.size() != kRelationFeatureCount)
    fail("EncodedFeatures.x_rel", "has " + std::to_string(f.x_rel.size()) + " values, expected " +
                                      std::to_string(kRelationFeatureCount));
  require_finite(f.x_rel, "EncodedFeatures.x_rel");
  require_finite(f.target_feature, "EncodedFeatures.target_feature");
  require_finite(f.source_feature, "EncodedFeatures.source_feature");
  validate(f.scene, "EncodedFeatures.scene");
  require_finite_non_negative(f.encode_ms, "EncodedFeatures.encode_ms");
}

void validate(const Instruction& i) {
  require_non_empty(i.request_id, "Instruction.request_id");
  require_id(i.request_id, "Instruction.request_id");
  validate_run_id(i.run_id, "Instruction.run_id");
  require_text(i.text, "Instruction.text");
  require_at_most(i.tokens.size(), bounds::kSteps, "Instruction.tokens", "items");
  for (const std::string& t : i.tokens) require_id(t, "Instruction.tokens[]");
  require_at_most(static_cast<std::size_t>(i.linguistic_attention.rows()), bounds::kSteps,
                  "Instruction.linguistic_attention", "rows");
  require_at_most(static_cast<std::size_t>(i.linguistic_attention.cols()), bounds::kAttended,
                  "Instruction.linguistic_attention", "columns");
  require_at_most(static_cast<std::size_t>(i.visual_attention.values.rows()), bounds::kSteps,
                  "Instruction.visual_attention", "maps");
  require_id(i.model_id, "Instruction.model_id");
  require_id(i.worker_id, "Instruction.worker_id");
  require_finite(i.linguistic_attention, "Instruction.linguistic_attention");
  validate(i.visual_attention, "Instruction.visual_attention");
  if (std::isnan(i.log_prob)) fail("Instruction.log_prob", "is NaN");
  require_finite_non_negative(i.encode_ms, "Instruction.encode_ms");
  require_finite_non_negative(i.decode_ms, "Instruction.decode_ms");
}

void validate(const MetricReport& r) {
  validate_run_id(r.run_id, "MetricReport.run_id");
  require_id(r.model_id, "MetricReport.model_id");
  static const char* const kBleu[4] = {"MetricReport.bleu_1", "MetricReport.bleu_2", "MetricReport.bleu_3",
                                       "MetricReport.bleu_4"};
  for (int n = 0; n < 4; ++n) require_finite_non_negative(r.bleu[n], kBleu[n]);
  require_finite_non_negative(r.rouge_l, "MetricReport.rouge_l");
  require_finite_non_negative(r.meteor, "MetricReport.meteor");
  require_finite_non_negative(r.cider, "MetricReport.cider");
  if (r.referential_success &&
      !(std::isfinite(*r.referential_success) && *r.referential_success >= 0 && *r.referential_success <= 1))
    fail("MetricReport.referential_success",
         "must be in [0, 1], got " + std::to_string(*r.referential_success));
}

void validate(const ComponentStatus& s) {
  require_non_empty(s.instance_id, "ComponentStatus.instance_id");
  require_id(s.instance_id, "ComponentStatus.instance_id");
  require_id(s.host, "ComponentStatus.host");
  require_text(s.last_error, "ComponentStatus.last_error");
  require_finite_non_negative(s.mean_latency_ms, "ComponentStatus.mean_latency_ms");
}

void validate(const RunControl& r) {
  validate_run_id(r.run_id, "RunControl.run_id");
  require_text(r.description, "RunControl.description");
}

}  // namespace aben::msg
