#pragma once
// A simulator object for hand-made scene graphs in tests (the referential check's test scenes).
// Header-only; a test that includes it links aben_sim.
#include <string>
#include <utility>

#include "aben/sim/scene_graph.hpp"

namespace aben::test {

inline sim::Object scene_object(int id, std::string kind, std::string colour, std::string size, int furniture,
                                int level, int order, Box box) {
  sim::Object o;
  o.id = id;
  o.kind = std::move(kind);
  o.colour = std::move(colour);
  o.size = std::move(size);
  o.furniture = furniture;
  o.level = level;
  o.order = order;
  o.box = box;
  return o;
}

}  // namespace aben::test
