#pragma once
// Pre-training crops from a data set: every object and every piece of furniture of the images
// of the chosen splits, labelled with its kind and colour (objects) or finish (furniture).
// Label lists: kinds = object kinds, then furniture kinds; colours = object colours, then the
// finishes that are not colours ("wooden", "metal").
#include <string>
#include <vector>

#include "data/dataset.hpp"
#include "vision/backbone_trainer.hpp"

namespace aben::vision {

struct CropLabels {
  std::vector<std::string> kinds, colours;
  int object_kinds = 0;  // kinds[0, object_kinds) are object kinds, the rest furniture
};

CropLabels crop_labels(const data::Dataset& ds);

struct DatasetCropOptions {
  bool furniture = true;        // include furniture crops
  float max_occluded = 0.6f;    // skip objects hidden more than this (scene graph "occluded")
};

// Images are loaded and converted to RGB. Throws data::DatasetError on an unreadable image.
CropSet dataset_crops(const data::Dataset& ds, const std::vector<data::Split>& splits, const CropLabels& labels,
                      const DatasetCropOptions& options = {});

}  // namespace aben::vision
