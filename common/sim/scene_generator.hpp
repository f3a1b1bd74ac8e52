#pragma once
// Procedural home scenes seen from a service robot's head camera, rendered with OpenCV.
// A scene is 1-3 pieces of furniture against a wall, with everyday objects on their
// surfaces and levels; the renderer returns the image and the full scene graph.
#include <cstdint>
#include <opencv2/core.hpp>

#include "aben/sim/scene_graph.hpp"

namespace aben::sim {

struct SceneConfig {
  int width = 640;
  int height = 480;
  int min_objects = 6;  // objects in the scene (before rejection of crowded surfaces)
  int max_objects = 16;
  double noise_sigma_max = 5.0;  // sensor noise, standard deviation in 8-bit levels
};

struct Scene {
  SceneGraph graph;
  cv::Mat image;  // CV_8UC3, BGR channel order (OpenCV's; cv::imwrite writes a normal RGB PNG)
};

// Deterministic: the same seed and config give the same graph and the same pixels.
Scene generate_scene(std::uint64_t seed, const SceneConfig& config = {});

// Draws boxes (targets green, sources blue, everything else thin gray when `all`) and
// optional text lines under the image. Used for previews and docs.
cv::Mat draw_annotations(const cv::Mat& bgr, const SceneGraph& graph, int target_id,
                         const std::vector<std::string>& lines, bool all_boxes = false);

}  // namespace aben::sim
