#pragma once
// The scene graph the simulator knows for every image: furniture with its levels, and the
// objects standing on them. It travels with each data-set image as JSON, so a reader (the
// referential check, a visualiser) can reason about the scene without the renderer.
//
// Conventions: image pixels, origin top-left; Box (x, y) is the top-left corner.
// Levels are counted from the top: level 0 is the top surface, level levels-1 the bottom.
// `order` is the left-to-right rank of an object among the objects on the same level of
// the same furniture (0 = leftmost, by box centre).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "aben/util/box.hpp"

namespace aben::sim {

struct Furniture {
  int id = 0;
  std::string kind;            // furniture_kinds(): "shelf", "wagon", ...
  std::string finish;          // finishes(): "wooden", "metal", "white", ...
  int levels = 1;              // surfaces objects stand on (shelf 3-4, wagon 2-3, others 1)
  Box box;                     // the whole piece in the image
  std::vector<float> level_y;  // (levels) image row of the front edge of each surface, top first
  friend bool operator==(const Furniture&, const Furniture&) = default;
};

struct Object {
  int id = 0;
  std::string kind;    // object_kinds()
  std::string colour;  // colours()
  std::string size;    // sizes(): "small" or "big"
  int furniture = 0;   // id of the Furniture it stands on (its source)
  int level = 0;       // level of that furniture, 0 = top
  int order = 0;       // left-to-right rank on that level, 0 = leftmost
  Box box;             // full extent of the object in the image (occluded parts included)
  float occluded = 0;  // share of the box hidden by nearer objects, 0..1
  friend bool operator==(const Object&, const Object&) = default;
};

struct SceneGraph {
  std::string image_id;
  int width = 640;
  int height = 480;
  std::vector<Furniture> furniture;
  std::vector<Object> objects;

  // Throw std::out_of_range naming the id when it is not in the scene.
  const Object& object(int id) const;
  const Furniture& furniture_of(int id) const;
  // "left", "right" or "middle" when the scene has several furniture of this piece's kind
  // (by box centre), "" when it is the only one.
  std::string side_of(int furniture_id) const;
  // Objects on the same furniture level, sorted left to right.
  std::vector<const Object*> on_level(int furniture_id, int level) const;
  // Throws std::invalid_argument naming the first inconsistency (duplicate id, unknown
  // furniture, level out of range, order not a permutation, ...).
  void validate() const;
  friend bool operator==(const SceneGraph&, const SceneGraph&) = default;
};

// JSON: boxes as [x, y, w, h]. from_json throws nlohmann::json exceptions on a missing or
// mistyped field; SceneGraph::validate() checks the content.
void to_json(nlohmann::json& j, const Furniture& f);
void from_json(const nlohmann::json& j, Furniture& f);
void to_json(nlohmann::json& j, const Object& o);
void from_json(const nlohmann::json& j, Object& o);
void to_json(nlohmann::json& j, const SceneGraph& g);
void from_json(const nlohmann::json& j, SceneGraph& g);

nlohmann::json box_to_json(const Box& b);
// Throws std::invalid_argument naming `field` unless j is an array of 4 numbers.
Box box_from_json(const nlohmann::json& j, const std::string& field);

}  // namespace aben::sim
