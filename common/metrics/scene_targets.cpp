#include "aben/metrics/scene_targets.hpp"

#include <nlohmann/json.hpp>
#include <stdexcept>

#include "aben/metrics/caption_io.hpp"

namespace aben::metrics {
namespace {

using nlohmann::json;

std::string label(const JsonRecord& r, const std::string& id) { return r.where + " (id \"" + id + "\")"; }

int get_target_id(const JsonRecord& r, const std::string& id) {
  auto it = r.value.find("target_id");
  if (it == r.value.end()) throw CaptionInputError(label(r, id) + ": missing field \"target_id\"");
  if (!it->is_number_integer())
    throw CaptionInputError(label(r, id) + ": field \"target_id\" must be an integer, got " +
                            std::string(it->type_name()));
  const long long v = it->get<long long>();
  if (v < 0 || v > 1'000'000'000)
    throw CaptionInputError(label(r, id) + ": field \"target_id\" must be a non-negative object id, got " +
                            std::to_string(v));
  return static_cast<int>(v);
}

sim::SceneGraph get_scene(const JsonRecord& r, const std::string& id) {
  auto it = r.value.find("scene");
  if (it == r.value.end()) throw CaptionInputError(label(r, id) + ": missing field \"scene\"");
  json parsed;
  const json* scene = &*it;
  if (it->is_string()) {
    try {
      parsed = json::parse(it->get<std::string>());
    } catch (const json::exception& e) {  // parse_error, and out_of_range for a number like 1e999
      throw CaptionInputError(label(r, id) + ": field \"scene\" is a string that is not JSON: " + e.what());
    }
    scene = &parsed;
  }
  if (!scene->is_object())
    throw CaptionInputError(label(r, id) + ": field \"scene\" must be a scene-graph object, got " +
                            std::string(scene->type_name()));
  sim::SceneGraph g;
  try {
    g = scene->get<sim::SceneGraph>();
  } catch (const json::exception& e) {
    // nlohmann: "[json.exception.out_of_range.403] key 'objects' not found" -> keep the part after "] ".
    std::string what = e.what();
    const auto pos = what.find("] ");
    throw CaptionInputError(label(r, id) +
                            ": field \"scene\": " + (pos == std::string::npos ? what : what.substr(pos + 2)));
  } catch (const std::invalid_argument& e) {  // box_from_json
    throw CaptionInputError(label(r, id) + ": field \"scene\": " + e.what());
  }
  try {
    g.validate();
  } catch (const std::invalid_argument& e) {
    throw CaptionInputError(label(r, id) + ": field \"scene\": " + e.what());
  }
  return g;
}

}  // namespace

SceneTable read_scene_targets(const std::string& path) {
  SceneTable out;
  for (const auto& r : read_json_records(path)) {
    const std::string id = json_record_id(r);
    SceneTarget t;
    t.target_id = get_target_id(r, id);
    t.scene = get_scene(r, id);
    t.where = r.where;
    try {
      check_scene_target(t, label(r, id) + ": field \"target_id\"");
    } catch (const std::invalid_argument& e) {
      throw CaptionInputError(e.what());
    }
    auto [pos, inserted] = out.emplace(id, std::move(t));
    if (!inserted)
      throw CaptionInputError(r.where + ": duplicate id \"" + id + "\" (first at " + pos->second.where +
                              ") in " + path);
  }
  return out;
}

SceneTable scene_targets_from_dataset(const data::Dataset& ds) {
  SceneTable out;
  const std::string file = (ds.root() / data::kAnnotationFile).string();
  for (const auto& s : ds.samples()) {
    const auto& image = ds.image_of(s);
    if (!image.scene || s.target_id < 0) continue;
    SceneTarget t{*image.scene, s.target_id, file + ": sample \"" + s.id + "\""};
    check_scene_target(t, t.where);
    out.emplace(s.id, std::move(t));
  }
  return out;
}

}  // namespace aben::metrics
