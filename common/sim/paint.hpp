#pragma once
// Internal drawing helpers of the scene renderer: shaded shape parts painted through a
// mask, so each part gets a gradient (cylinder, sphere, flat, glass) under one light.
#include <functional>
#include <opencv2/core.hpp>
#include <vector>

namespace aben::sim::paint {

enum class Shade { kFlat, kCylinder, kSphere, kGlass, kMatte };

struct Light {
  float lx = -0.4f, ly = -0.5f,
        lz = 0.77f;  // unit direction towards the light (x right, y down, z to camera)
  float ambient = 0.45f;
  float diffuse = 0.6f;
};

// The image plus an id buffer: every painted pixel records which object covers it.
struct Canvas {
  cv::Mat3b img;  // (H, W) BGR
  cv::Mat1s ids;  // (H, W) object id + 1 of the nearest painted object, 0 = none
  Light light;
};

// A part is a mask in a local rectangle of the canvas.
struct Part {
  cv::Rect rect;   // canvas coordinates of the mask
  cv::Mat1b mask;  // (rect.height, rect.width) 255 inside the part
};

// Builds a part from a drawing function called with a mask and the offset to subtract
// from canvas coordinates.
Part make_part(const cv::Rect& bounds, const std::function<void(cv::Mat1b&, cv::Point2f offset)>& draw);
Part ellipse_part(cv::Point2f centre, cv::Size2f axes, float angle_deg = 0);
Part poly_part(const std::vector<cv::Point2f>& pts);
Part rect_part(float x, float y, float w, float h, float corner = 0);

// Paints `part` in `bgr` with shading `shade`; `id` >= 0 marks the id buffer.
// `shine` adds a specular highlight (0..1). `alpha` < 1 blends with what is below.
void fill(Canvas& c, const Part& part, cv::Vec3f bgr, Shade shade, int id = -1, float shine = 0,
          float alpha = 1.0f);
// A soft dark ellipse (contact shadow).
void shadow(Canvas& c, cv::Point2f centre, cv::Size2f axes, float strength);
// Straight line in canvas coordinates, anti-aliased.
void line(Canvas& c, cv::Point2f a, cv::Point2f b, cv::Vec3f bgr, float thickness, int id = -1);

cv::Vec3f scale(cv::Vec3f c, float k);
cv::Vec3f mix(cv::Vec3f a, cv::Vec3f b, float t);

}  // namespace aben::sim::paint
