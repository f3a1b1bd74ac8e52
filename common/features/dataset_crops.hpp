#pragma once
// Pre-training crops from a data set: every object and every piece of furniture of the images
// of the chosen splits, labelled with its kind and colour (objects) or finish (furniture).
// Label lists: kinds = object kinds, then furniture kinds; colours = object colours, then the
// finishes that are not colours ("wooden", "metal"). A furniture kind whose pieces differ in their
// number of levels (simulated shelves have 3 or 4, wagons 2 or 3) gets one label per count,
// "shelf (4 levels)": the source feature must tell a shelf's third level from its bottom one, and
// the box alone cannot.
#include <string>
#include <utility>
#include <vector>

#include "aben/data/dataset.hpp"
#include "aben/vision/backbone_trainer.hpp"

namespace aben::features {

struct CropLabels {
  std::vector<std::string> kinds, colours;
  int object_kinds = 0;  // kinds[0, object_kinds) are object kinds, the rest furniture
  // Per furniture label (kinds[object_kinds + i]): its kind and number of levels (0: any).
  std::vector<std::pair<std::string, int>> furniture;
  // Index into `kinds` of a piece of furniture, -1 when the kind is unknown.
  int furniture_index(const std::string& kind, int levels) const;
};

CropLabels crop_labels(const data::Dataset& ds);

struct DatasetCropOptions {
  bool furniture = true;      // include furniture crops
  float max_occluded = 0.6f;  // skip objects hidden more than this (scene graph "occluded")
};

// Images are loaded and converted to RGB. Throws data::DatasetError on an unreadable image.
vision::CropSet dataset_crops(const data::Dataset& ds, const std::vector<data::Split>& splits,
                              const CropLabels& labels, const DatasetCropOptions& options = {});

}  // namespace aben::features
