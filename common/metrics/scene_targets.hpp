#pragma once
// Where the scenes of the referential check come from (referential_success.hpp):
//   - a scenes file: a JSON array (or an object with an "items" array) or JSON Lines of
//       {"id": "img0000_t0", "target_id": 3, "scene": {scene graph object}}
//     ids as in caption_io.hpp (string or integer); "scene" is the sim::SceneGraph JSON
//     (image_id, width, height, furniture, objects), or a string holding that JSON;
//   - a data set directory (data/dataset.hpp): every sample with a scene graph, by sample id.
#include <filesystem>
#include <string>

#include "aben/data/dataset.hpp"
#include "aben/metrics/referential_success.hpp"

namespace aben::metrics {

// Throws CaptionInputError naming the file, the line (JSON Lines) or item, the id and the
// field: a missing or mistyped id / target_id / scene, a scene that does not parse or
// validate (sim::SceneGraph::validate), a target_id that is not an object of its scene, a
// duplicate id.
SceneTable read_scene_targets(const std::string& path);

// The scene of every sample of `ds` whose image has a scene graph and whose target is in
// it, keyed by Sample::id; `where` names the annotation file and the sample.
SceneTable scene_targets_from_dataset(const data::Dataset& ds);

}  // namespace aben::metrics
