#include "aben/features/dataset_crops.hpp"

#include <algorithm>
#include <map>
#include <set>

namespace aben::features {

using vision::bgr_to_rgb;
using vision::CropSet;

namespace {
int index_of(const std::vector<std::string>& v, const std::string& s) {
  const auto it = std::find(v.begin(), v.end(), s);
  return it == v.end() ? -1 : static_cast<int>(it - v.begin());
}
// Levels of furniture piece `f` of `im` from the scene graph; 0 without one.
int levels_of(const data::ImageEntry& im, const data::LabeledBox& f) {
  if (!im.scene) return 0;
  for (const auto& p : im.scene->furniture)
    if (p.id == f.id) return p.levels;
  return 0;
}
}  // namespace

int CropLabels::furniture_index(const std::string& kind, int levels) const {
  for (std::size_t i = 0; i < furniture.size(); ++i)
    if (furniture[i].first == kind && (furniture[i].second == 0 || furniture[i].second == levels))
      return object_kinds + static_cast<int>(i);
  return -1;
}

CropLabels crop_labels(const data::Dataset& ds) {
  CropLabels l;
  l.kinds = ds.object_kinds();
  l.object_kinds = static_cast<int>(l.kinds.size());
  std::map<std::string, std::set<int>> levels;
  for (const auto& im : ds.images())
    for (const auto& f : im.furniture) levels[f.kind].insert(levels_of(im, f));
  for (const auto& k : ds.furniture_kinds()) {
    const auto it = levels.find(k);
    if (it == levels.end() || it->second.size() < 2 || it->second.count(0)) {
      l.furniture.emplace_back(k, 0);
      l.kinds.push_back(k);
      continue;
    }
    for (int n : it->second) {
      l.furniture.emplace_back(k, n);
      l.kinds.push_back(k + " (" + std::to_string(n) + " levels)");
    }
  }
  l.colours = ds.colours();
  for (const auto& im : ds.images())
    for (const auto& f : im.furniture)
      if (index_of(l.colours, f.colour) < 0) l.colours.push_back(f.colour);
  return l;
}

CropSet dataset_crops(const data::Dataset& ds, const std::vector<data::Split>& splits,
                      const CropLabels& labels, const DatasetCropOptions& options) {
  CropSet set;
  for (const auto& im : ds.images()) {
    if (std::find(splits.begin(), splits.end(), im.split) == splits.end()) continue;
    const int image = static_cast<int>(set.images.size());
    set.images.push_back(bgr_to_rgb(ds.load_image(im)));
    for (const auto& o : im.objects) {
      if (im.scene) {
        const auto it = std::find_if(im.scene->objects.begin(), im.scene->objects.end(),
                                     [&](const auto& so) { return so.id == o.id; });
        if (it != im.scene->objects.end() && it->occluded > options.max_occluded) continue;
      }
      set.examples.push_back(
          {image, o.box, index_of(labels.kinds, o.kind), index_of(labels.colours, o.colour)});
    }
    if (!options.furniture) continue;
    for (const auto& f : im.furniture)
      set.examples.push_back({image, f.box, labels.furniture_index(f.kind, levels_of(im, f)),
                              index_of(labels.colours, f.colour)});
  }
  return set;
}

}  // namespace aben::features
