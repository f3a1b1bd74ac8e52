#include "aben/sim/scene_graph.hpp"

#include <algorithm>
#include <climits>
#include <cstdint>
#include <stdexcept>

namespace aben::sim {

const Object& SceneGraph::object(int id) const {
  for (const auto& o : objects)
    if (o.id == id) return o;
  throw std::out_of_range("scene " + image_id + ": no object with id " + std::to_string(id));
}

const Furniture& SceneGraph::furniture_of(int id) const {
  for (const auto& f : furniture)
    if (f.id == id) return f;
  throw std::out_of_range("scene " + image_id + ": no furniture with id " + std::to_string(id));
}

std::string SceneGraph::side_of(int furniture_id) const {
  const Furniture& me = furniture_of(furniture_id);
  int same = 0, left_of_me = 0;
  for (const auto& f : furniture) {
    if (f.kind != me.kind) continue;
    ++same;
    if (f.id != me.id && f.box.center_x() < me.box.center_x()) ++left_of_me;
  }
  if (same < 2) return {};
  if (left_of_me == 0) return "left";
  if (left_of_me == same - 1) return "right";
  return "middle";
}

std::vector<const Object*> SceneGraph::on_level(int furniture_id, int level) const {
  std::vector<const Object*> out;
  for (const auto& o : objects)
    if (o.furniture == furniture_id && o.level == level) out.push_back(&o);
  std::sort(out.begin(), out.end(), [](const Object* a, const Object* b) { return a->order < b->order; });
  return out;
}

void SceneGraph::validate() const {
  const std::string where = "scene " + image_id + ": ";
  if (width <= 0 || height <= 0) throw std::invalid_argument(where + "non-positive image size");
  for (std::size_t i = 0; i < furniture.size(); ++i) {
    const auto& f = furniture[i];
    for (std::size_t k = 0; k < i; ++k)
      if (furniture[k].id == f.id)
        throw std::invalid_argument(where + "duplicate furniture id " + std::to_string(f.id));
    if (f.levels < 1)
      throw std::invalid_argument(where + "furniture " + std::to_string(f.id) + " has no level");
    if (!f.level_y.empty() && static_cast<int>(f.level_y.size()) != f.levels)
      throw std::invalid_argument(where + "furniture " + std::to_string(f.id) + ": level_y has " +
                                  std::to_string(f.level_y.size()) + " values for " +
                                  std::to_string(f.levels) + " levels");
    validate_box(f.box, width, height, where + "furniture " + std::to_string(f.id) + " box");
  }
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const auto& o = objects[i];
    const std::string name = where + "object " + std::to_string(o.id);
    for (std::size_t k = 0; k < i; ++k)
      if (objects[k].id == o.id)
        throw std::invalid_argument(where + "duplicate object id " + std::to_string(o.id));
    const Furniture* f = nullptr;
    for (const auto& ff : furniture)
      if (ff.id == o.furniture) f = &ff;
    if (!f) throw std::invalid_argument(name + ": unknown furniture " + std::to_string(o.furniture));
    if (o.level < 0 || o.level >= f->levels)
      throw std::invalid_argument(name + ": level " + std::to_string(o.level) + " out of range");
    if (o.kind.empty()) throw std::invalid_argument(name + ": empty kind");
    validate_box(o.box, width, height, name + " box");
  }
  for (const auto& f : furniture)
    for (int l = 0; l < f.levels; ++l) {
      const auto row = on_level(f.id, l);
      for (std::size_t r = 0; r < row.size(); ++r)
        if (row[r]->order != static_cast<int>(r))
          throw std::invalid_argument(where + "furniture " + std::to_string(f.id) + " level " +
                                      std::to_string(l) + ": orders are not 0.." +
                                      std::to_string(row.size() - 1));
    }
}

namespace {

// j.at(key) as an int. get<int>() would cast a float (undefined behaviour for 1e30) and wrap an
// integer beyond int, so both are refused instead.
int int_at(const nlohmann::json& j, const char* key) {
  const nlohmann::json& v = j.at(key);
  const bool fits = v.is_number_unsigned() ? v.get<std::uint64_t>() <= INT_MAX
                    : v.is_number_integer()
                        ? v.get<std::int64_t>() >= INT_MIN && v.get<std::int64_t>() <= INT_MAX
                        : false;
  if (!fits)
    throw std::invalid_argument(std::string(key) + ": expected an integer within int, got " + v.dump());
  return static_cast<int>(v.get<std::int64_t>());
}

}  // namespace

nlohmann::json box_to_json(const Box& b) { return nlohmann::json::array({b.x, b.y, b.w, b.h}); }

Box box_from_json(const nlohmann::json& j, const std::string& field) {
  if (!j.is_array() || j.size() != 4)
    throw std::invalid_argument(field + ": expected an array [x, y, w, h] of 4 numbers");
  for (const auto& v : j)
    if (!v.is_number()) throw std::invalid_argument(field + ": expected an array [x, y, w, h] of 4 numbers");
  return Box{j[0].get<float>(), j[1].get<float>(), j[2].get<float>(), j[3].get<float>()};
}

void to_json(nlohmann::json& j, const Furniture& f) {
  j = nlohmann::json{{"id", f.id},
                     {"kind", f.kind},
                     {"finish", f.finish},
                     {"levels", f.levels},
                     {"box", box_to_json(f.box)},
                     {"level_y", f.level_y}};
}
void from_json(const nlohmann::json& j, Furniture& f) {
  f.id = int_at(j, "id");
  f.kind = j.at("kind").get<std::string>();
  f.finish = j.at("finish").get<std::string>();
  f.levels = int_at(j, "levels");
  f.box = box_from_json(j.at("box"), "furniture " + std::to_string(f.id) + " box");
  f.level_y = j.value("level_y", std::vector<float>{});
}
void to_json(nlohmann::json& j, const Object& o) {
  j = nlohmann::json{{"id", o.id},
                     {"kind", o.kind},
                     {"colour", o.colour},
                     {"size", o.size},
                     {"furniture", o.furniture},
                     {"level", o.level},
                     {"order", o.order},
                     {"box", box_to_json(o.box)},
                     {"occluded", o.occluded}};
}
void from_json(const nlohmann::json& j, Object& o) {
  o.id = int_at(j, "id");
  o.kind = j.at("kind").get<std::string>();
  o.colour = j.at("colour").get<std::string>();
  o.size = j.at("size").get<std::string>();
  o.furniture = int_at(j, "furniture");
  o.level = int_at(j, "level");
  o.order = int_at(j, "order");
  o.box = box_from_json(j.at("box"), "object " + std::to_string(o.id) + " box");
  o.occluded = j.value("occluded", 0.0f);
}
void to_json(nlohmann::json& j, const SceneGraph& g) {
  j = nlohmann::json{{"image_id", g.image_id},
                     {"width", g.width},
                     {"height", g.height},
                     {"furniture", g.furniture},
                     {"objects", g.objects}};
}
void from_json(const nlohmann::json& j, SceneGraph& g) {
  g.image_id = j.at("image_id").get<std::string>();
  g.width = int_at(j, "width");
  g.height = int_at(j, "height");
  g.furniture = j.at("furniture").get<std::vector<Furniture>>();
  g.objects = j.at("objects").get<std::vector<Object>>();
}

}  // namespace aben::sim
