#pragma once
// Writes fetching instructions in the manner of three human labelers. Every sentence's
// referring expression picks out its target uniquely (checked with sim/referring.hpp);
// sentences are lowercase with no final period (paper, Section V-A).
#include <string>
#include <vector>

#include "aben/sim/referring.hpp"
#include "aben/sim/rng.hpp"
#include "aben/sim/scene_graph.hpp"

namespace aben::sim {

struct WriterConfig {
  double misspelling_rate = 0.05;   // share of sentences with one human-like typo
  double over_specification = 0.3;  // share of sentences with more attributes than needed
  double source_rate = 0.85;        // share of sentences that name the source furniture
};

// All descriptions of `target_id` that pick it out and nothing else, simplest first.
std::vector<Description> unique_descriptions(const SceneGraph& g, int target_id);
// Fewest attributes among the unique descriptions, or -1 if the target has none.
int description_cost(const Description& d);
// True when the target cannot be made unique without a relation to a landmark.
bool needs_relation(const SceneGraph& g, int target_id);
// True when another object of the scene has the target's kind.
bool type_ambiguous(const SceneGraph& g, int target_id);

// Renders a description as a sentence in labeler `style` (0, 1, 2).
std::string render_sentence(const Description& d, int style, Rng& rng);

// `count` (1-3) distinct references, labeler i writes reference i. Returns fewer (maybe
// none) only if the target has no unique description.
std::vector<std::string> write_references(const SceneGraph& g, int target_id, int count, Rng& rng,
                                          const WriterConfig& config = {});
// The same with the unique descriptions already computed (unique_descriptions(g, target_id)).
std::vector<std::string> write_references(const SceneGraph& g, int target_id, int count, Rng& rng,
                                          const WriterConfig& config, const std::vector<Description>& unique);

}  // namespace aben::sim
