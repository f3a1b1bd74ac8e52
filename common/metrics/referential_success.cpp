#include "aben/metrics/referential_success.hpp"

#include <algorithm>
#include <optional>
#include <stdexcept>

#include "aben/sim/referential.hpp"
#include "aben/util/parallel.hpp"

namespace aben::metrics {

void check_scene_target(const SceneTarget& target, const std::string& where) {
  const auto& objects = target.scene.objects;
  const bool found = std::any_of(objects.begin(), objects.end(),
                                 [&](const sim::Object& o) { return o.id == target.target_id; });
  if (found) return;
  std::string ids;
  for (std::size_t k = 0; k < objects.size() && k < 20; ++k)
    ids += (k ? ", " : "") + std::to_string(objects[k].id);
  if (objects.size() > 20) ids += ", ...";
  throw std::invalid_argument(where + ": target_id " + std::to_string(target.target_id) +
                              " is not an object of scene \"" + target.scene.image_id +
                              "\" (object ids: " + (ids.empty() ? "none" : ids) + ")");
}

std::size_t add_referential_success(CorpusScores& scores, const std::vector<CaptionItem>& items,
                                    const SceneTable& scenes, int threads) {
  const bool per_item = !scores.items.empty();
  if (per_item && scores.items.size() != items.size())
    throw std::invalid_argument("add_referential_success: scores have " +
                                std::to_string(scores.items.size()) + " per-item entries for " +
                                std::to_string(items.size()) + " items");
  std::vector<const SceneTarget*> target(items.size(), nullptr);
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (per_item && scores.items[i].id != items[i].id)
      throw std::invalid_argument("add_referential_success: per-item entry " + std::to_string(i) +
                                  " has id \"" + scores.items[i].id + "\", item " + std::to_string(i) +
                                  " has id \"" + items[i].id + "\"");
    auto it = scenes.find(items[i].id);
    if (it == scenes.end()) continue;
    const std::string where =
        it->second.where.empty() ? "scene of item " + std::to_string(i) : it->second.where;
    check_scene_target(it->second, where + " (id \"" + items[i].id + "\")");
    target[i] = &it->second;
  }

  std::vector<std::optional<sim::ReferentialResult>> results(items.size());
  util::parallel_for(items.size(), threads, [&](std::size_t i) {
    if (target[i])
      results[i] = sim::check_reference(target[i]->scene, target[i]->target_id, items[i].candidate);
  });

  std::size_t scored = 0, passed = 0;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (!results[i]) {
      if (per_item) {
        scores.items[i].referential_success.reset();
        scores.items[i].referential_reason.clear();
      }
      continue;
    }
    ++scored;
    if (results[i]->passes) ++passed;
    if (per_item) {
      scores.items[i].referential_success = results[i]->passes ? 1.0 : 0.0;
      scores.items[i].referential_reason = results[i]->reason;
    }
  }
  scores.referential_scored = scored;
  scores.referential_passed = passed;
  if (scored)
    scores.referential_success = static_cast<double>(passed) / static_cast<double>(scored);
  else
    scores.referential_success.reset();
  return scored;
}

}  // namespace aben::metrics
