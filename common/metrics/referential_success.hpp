#pragma once
// Referential success: the share of generated instructions that pick out their target, and
// only it, in the scene graph the simulator knows for the image (sim/referential.hpp's
// check_reference). n-gram metrics cannot tell "the cup" from "the red cup left of the
// apple" when there are three cups; this check can.
//
//   SceneTable scenes = read_scene_targets("scenes.jsonl");   // scene_targets.hpp
//   CorpusScores scores = score_corpus(items, opt);
//   add_referential_success(scores, items, scenes);
//   scores.referential_success   // passed / scored, over the items that have a scene
//   scores.items[i].referential_success, .referential_reason   // when opt.per_item
//
// Kept apart from score_corpus so aben_metrics stays free of simulator types; this unit is
// the library aben_metrics_referential (links aben_sim, aben_data).
#include <cstddef>
#include <string>
#include <unordered_map>
#include <vector>

#include "aben/metrics/corpus.hpp"
#include "aben/metrics/types.hpp"
#include "aben/sim/scene_graph.hpp"

namespace aben::metrics {

// The scene of one item and the id of its target object in it.
struct SceneTarget {
  sim::SceneGraph scene;
  int target_id = -1;
  std::string where;  // where it was read ("scenes.jsonl:3"), for messages
};

// Scenes by item id (a prediction's / data-set sample's id).
using SceneTable = std::unordered_map<std::string, SceneTarget>;

// Throws std::invalid_argument naming `where` and the scene when `target.target_id` is not
// an object of `target.scene`.
void check_scene_target(const SceneTarget& target, const std::string& where);

// Runs the referential check on every item whose id is in `scenes` (on `threads` workers,
// 0: one per core) and fills scores.referential_success (passed / scored),
// referential_scored, referential_passed and, when scores.items is filled (per_item), each
// scored item's referential_success (1 or 0) and referential_reason. Items without a scene
// are left out of the share and keep an empty value. When no item has a scene,
// referential_success stays empty. Returns the number of items scored.
// Throws std::invalid_argument when scores.items does not match `items` (size or ids) or
// when a target id is not in its scene (naming the item, its id and where the scene came from).
std::size_t add_referential_success(CorpusScores& scores, const std::vector<CaptionItem>& items,
                                    const SceneTable& scenes, int threads = 0);

}  // namespace aben::metrics
