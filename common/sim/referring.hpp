#pragma once
// The meaning of a referring expression over a scene graph. The instruction writer builds
// Descriptions and keeps those that pick out exactly its target; the referential check
// parses a sentence back into a Description and evaluates it the same way.
#include <string>
#include <vector>

#include "aben/sim/scene_graph.hpp"

namespace aben::sim {

enum class Relation { kNone, kNextTo, kLeftOf, kRightOf, kBetween, kAbove, kBelow, kSameLevel };

// A noun phrase naming an object: kind (or a category noun such as "fruit") plus optional
// colour and size. Empty strings mean "not said".
struct ObjectPhrase {
  std::string kind;  // object kind, or "fruit" / "toy"
  std::string colour;
  std::string size;
  friend bool operator==(const ObjectPhrase&, const ObjectPhrase&) = default;
};

// The source: furniture kind plus optional finish ("metal") and side ("left"/"right"/"middle").
struct SourcePhrase {
  std::string kind;
  std::string finish;
  std::string side;
  friend bool operator==(const SourcePhrase&, const SourcePhrase&) = default;
};

// Level words: "top" = 0, "second" = 1, "third" = 2, "bottom" = last, "middle" = 1 of 3.
// They only match furniture with 2 or more levels.
struct Description {
  ObjectPhrase target;
  SourcePhrase source;  // kind empty = source not said
  std::string level;    // "", "top", "second", "third", "middle", "bottom"
  Relation relation = Relation::kNone;
  std::vector<ObjectPhrase> landmarks;  // 1 landmark, 2 for kBetween
  friend bool operator==(const Description&, const Description&) = default;
};

const char* relation_name(Relation r);
// The level words a Description can hold: "top", "second", "third", "middle", "bottom".
const std::vector<std::string>& level_words();

bool object_matches(const SceneGraph& g, const Object& o, const ObjectPhrase& p);
bool source_matches(const SceneGraph& g, const Furniture& f, const SourcePhrase& p);
bool level_matches(const SceneGraph& g, const Object& o, const std::string& level);
// True when `o` stands in relation `r` to landmark `l` ("o is next to l").
bool related(const SceneGraph& g, const Object& o, Relation r, const Object& l);
// Ids of all objects the description picks out, ascending.
std::vector<int> evaluate(const SceneGraph& g, const Description& d);

}  // namespace aben::sim
