#include "aben/sim/referring.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>

#include "aben/sim/vocabulary.hpp"
#include "aben/util/enum_names.hpp"

namespace aben::sim {

const char* relation_name(Relation r) {
  static constexpr const char* kNames[] = {"none",  "next to", "left of",      "right of", "between",
                                           "above", "below",   "same level as"};  // indexed by Relation
  static_assert(std::size(kNames) == static_cast<std::size_t>(Relation::kSameLevel) + 1);
  return util::enum_name(r, kNames);
}

bool object_matches(const SceneGraph&, const Object& o, const ObjectPhrase& p) {
  if (p.kind.empty()) return false;
  if (is_category(p.kind)) {
    if (category_of(o.kind) != p.kind) return false;
  } else if (o.kind != p.kind) {
    return false;
  }
  if (!p.colour.empty() && o.colour != p.colour) return false;
  if (!p.size.empty() && o.size != p.size) return false;
  return true;
}

bool source_matches(const SceneGraph& g, const Furniture& f, const SourcePhrase& p) {
  if (p.kind.empty()) return true;
  if (f.kind != p.kind) return false;
  if (!p.finish.empty() && f.finish != p.finish) return false;
  if (!p.side.empty() && g.side_of(f.id) != p.side) return false;
  return true;
}

const std::vector<std::string>& level_words() {
  static const std::vector<std::string> k = {"top", "second", "third", "middle", "bottom"};
  return k;
}

bool level_matches(const SceneGraph& g, const Object& o, const std::string& level) {
  if (level.empty()) return true;
  const Furniture& f = g.furniture_of(o.furniture);
  if (f.levels < 2) return false;
  if (level == "top") return o.level == 0;
  if (level == "bottom") return o.level == f.levels - 1;
  if (level == "second") return o.level == 1;
  if (level == "third") return o.level == 2;
  if (level == "middle") return f.levels == 3 && o.level == 1;
  return false;
}

namespace {
float x_overlap(const Box& a, const Box& b) { return std::min(a.right(), b.right()) - std::max(a.x, b.x); }
bool vertically_aligned(const Object& o, const Object& l) {
  return x_overlap(o.box, l.box) > 0.25f * std::min(o.box.w, l.box.w);
}
}  // namespace

bool related(const SceneGraph&, const Object& o, Relation r, const Object& l) {
  if (o.id == l.id) return false;
  if (o.furniture != l.furniture) return false;
  const bool same_level = o.level == l.level;
  switch (r) {
    case Relation::kNone:
      return true;
    case Relation::kNextTo:
      return same_level && std::abs(o.order - l.order) == 1;
    case Relation::kLeftOf:
      return same_level && o.order == l.order - 1;
    case Relation::kRightOf:
      return same_level && o.order == l.order + 1;
    case Relation::kSameLevel:
      return same_level;
    case Relation::kAbove:
      return o.level == l.level - 1 && vertically_aligned(o, l);
    case Relation::kBelow:
      return o.level == l.level + 1 && vertically_aligned(o, l);
    case Relation::kBetween:
      return false;  // needs two landmarks, see evaluate()
  }
  return false;
}

namespace {
bool relation_holds(const SceneGraph& g, const Object& o, const Description& d) {
  if (d.relation == Relation::kNone) return true;
  if (d.relation == Relation::kBetween) {
    if (d.landmarks.size() != 2) return false;
    for (const auto& a : g.objects) {
      if (!object_matches(g, a, d.landmarks[0]) || !related(g, o, Relation::kNextTo, a)) continue;
      for (const auto& b : g.objects) {
        if (b.id == a.id || !object_matches(g, b, d.landmarks[1])) continue;
        if (related(g, o, Relation::kNextTo, b) && (a.order - o.order) * (b.order - o.order) < 0) return true;
      }
    }
    return false;
  }
  if (d.landmarks.empty()) return false;
  for (const auto& l : g.objects)
    if (object_matches(g, l, d.landmarks[0]) && related(g, o, d.relation, l)) return true;
  return false;
}
}  // namespace

std::vector<int> evaluate(const SceneGraph& g, const Description& d) {
  std::vector<int> out;
  for (const auto& o : g.objects) {
    if (!object_matches(g, o, d.target)) continue;
    if (!d.source.kind.empty() && !source_matches(g, g.furniture_of(o.furniture), d.source)) continue;
    if (!level_matches(g, o, d.level)) continue;
    if (!relation_holds(g, o, d)) continue;
    out.push_back(o.id);
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace aben::sim
