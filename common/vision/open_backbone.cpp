#include "aben/vision/open_backbone.hpp"

#include "aben/vision/dnn_backbone.hpp"
#include "aben/vision/native_backbone.hpp"

namespace aben::vision {

std::unique_ptr<Backbone> open_backbone(const BackboneSpec& spec) {
  if (spec.path.extension() == ".ckpt") return NativeBackbone::load(spec.path);
  DnnBackboneConfig c;
  c.model = spec.path;
  c.config = spec.config;
  c.layer = spec.layer;
  c.scene_size = c.crop_size = spec.size;
  c.bgr_input = spec.bgr;
  return std::make_unique<DnnBackbone>(c);
}

}  // namespace aben::vision
