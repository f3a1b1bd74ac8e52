#pragma once
// A hand-made scene graph for the referential-success tests.
//  metal wagon (furniture 0), top level:  red cup(0) | red apple(1) | red cup(2)
//  metal wagon, bottom level:             blue glass(3)
//  wooden table (furniture 1):            red cup(4, big) | brown teddy bear(5)
// "the cup" names three objects; "the red cup to the left of the apple" names only cup 0.
#include <string>

#include "aben/sim/scene_graph.hpp"
#include "support/scene_object.hpp"

namespace aben::metrics::test {

inline sim::SceneGraph hand_scene() {
  using aben::test::scene_object;
  sim::SceneGraph g;
  g.image_id = "hand";
  g.furniture = {sim::Furniture{0, "wagon", "metal", 2, Box{10, 100, 150, 200}, {150, 250}},
                 sim::Furniture{1, "table", "wooden", 1, Box{200, 200, 180, 150}, {220}}};
  g.objects = {scene_object(0, "cup", "red", "small", 0, 0, 0, Box{20, 120, 20, 25}),
               scene_object(1, "apple", "red", "small", 0, 0, 1, Box{70, 125, 20, 20}),
               scene_object(2, "cup", "red", "small", 0, 0, 2, Box{120, 120, 20, 25}),
               scene_object(3, "glass", "blue", "big", 0, 1, 0, Box{65, 210, 22, 35}),
               scene_object(4, "cup", "red", "big", 1, 0, 0, Box{220, 180, 25, 30}),
               scene_object(5, "teddy bear", "brown", "big", 1, 0, 1, Box{300, 150, 50, 60})};
  g.validate();
  return g;
}

}  // namespace aben::metrics::test
