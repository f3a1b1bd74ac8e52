#include "vision/dataset_crops.hpp"

#include <algorithm>

namespace aben::vision {

namespace {
int index_of(const std::vector<std::string>& v, const std::string& s) {
  const auto it = std::find(v.begin(), v.end(), s);
  return it == v.end() ? -1 : static_cast<int>(it - v.begin());
}
}  // namespace

CropLabels crop_labels(const data::Dataset& ds) {
  CropLabels l;
  l.kinds = ds.object_kinds();
  l.object_kinds = static_cast<int>(l.kinds.size());
  for (const auto& k : ds.furniture_kinds()) l.kinds.push_back(k);
  l.colours = ds.colours();
  for (const auto& im : ds.images())
    for (const auto& f : im.furniture)
      if (index_of(l.colours, f.colour) < 0) l.colours.push_back(f.colour);
  return l;
}

CropSet dataset_crops(const data::Dataset& ds, const std::vector<data::Split>& splits, const CropLabels& labels,
                      const DatasetCropOptions& options) {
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
      set.examples.push_back({image, o.box, index_of(labels.kinds, o.kind), index_of(labels.colours, o.colour)});
    }
    if (!options.furniture) continue;
    for (const auto& f : im.furniture)
      set.examples.push_back({image, f.box, labels.object_kinds + index_of(ds.furniture_kinds(), f.kind),
                              index_of(labels.colours, f.colour)});
  }
  return set;
}

}  // namespace aben::vision
