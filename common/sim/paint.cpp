#include "aben/sim/paint.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace aben::sim::paint {

namespace {
constexpr int kShift = 4;  // sub-pixel bits for OpenCV drawing
cv::Point fx(cv::Point2f p) { return {cvRound(p.x * (1 << kShift)), cvRound(p.y * (1 << kShift))}; }
}  // namespace

cv::Vec3f scale(cv::Vec3f c, float k) { return c * k; }
cv::Vec3f mix(cv::Vec3f a, cv::Vec3f b, float t) { return a * (1 - t) + b * t; }

Part make_part(const cv::Rect& bounds, const std::function<void(cv::Mat1b&, cv::Point2f)>& draw) {
  Part p;
  p.rect = bounds;
  if (p.rect.width <= 0 || p.rect.height <= 0) p.rect = cv::Rect(bounds.x, bounds.y, 1, 1);
  p.mask = cv::Mat1b::zeros(p.rect.height, p.rect.width);
  draw(p.mask, cv::Point2f(static_cast<float>(p.rect.x), static_cast<float>(p.rect.y)));
  return p;
}

Part ellipse_part(cv::Point2f c, cv::Size2f axes, float angle) {
  const float r = std::max(axes.width, axes.height) + 2;
  const cv::Rect b(static_cast<int>(std::floor(c.x - r)), static_cast<int>(std::floor(c.y - r)),
                   static_cast<int>(std::ceil(2 * r)) + 1, static_cast<int>(std::ceil(2 * r)) + 1);
  return make_part(b, [&](cv::Mat1b& m, cv::Point2f o) {
    cv::ellipse(m, fx(c - o),
                cv::Size(cvRound(axes.width * (1 << kShift)), cvRound(axes.height * (1 << kShift))), angle, 0,
                360, cv::Scalar(255), cv::FILLED, cv::LINE_AA, kShift);
  });
}

Part poly_part(const std::vector<cv::Point2f>& pts) {
  float x0 = 1e9f, y0 = 1e9f, x1 = -1e9f, y1 = -1e9f;
  for (const auto& p : pts) {
    x0 = std::min(x0, p.x);
    y0 = std::min(y0, p.y);
    x1 = std::max(x1, p.x);
    y1 = std::max(y1, p.y);
  }
  const cv::Rect b(static_cast<int>(std::floor(x0)) - 1, static_cast<int>(std::floor(y0)) - 1,
                   static_cast<int>(std::ceil(x1 - x0)) + 3, static_cast<int>(std::ceil(y1 - y0)) + 3);
  return make_part(b, [&](cv::Mat1b& m, cv::Point2f o) {
    std::vector<cv::Point> q;
    for (const auto& p : pts) q.push_back(fx(p - o));
    cv::fillPoly(m, std::vector<std::vector<cv::Point>>{q}, cv::Scalar(255), cv::LINE_AA, kShift);
  });
}

Part rect_part(float x, float y, float w, float h, float corner) {
  if (corner <= 0.5f) return poly_part({{x, y}, {x + w, y}, {x + w, y + h}, {x, y + h}});
  corner = std::min({corner, w / 2, h / 2});
  std::vector<cv::Point2f> pts;
  const float cx[4] = {x + w - corner, x + w - corner, x + corner, x + corner};
  const float cy[4] = {y + corner, y + h - corner, y + h - corner, y + corner};
  const float start[4] = {-90, 0, 90, 180};
  for (int k = 0; k < 4; ++k)
    for (int a = 0; a <= 6; ++a) {
      const float t = static_cast<float>((start[k] + 15.0f * a) * CV_PI / 180.0);
      pts.push_back({cx[k] + corner * std::cos(t), cy[k] + corner * std::sin(t)});
    }
  return poly_part(pts);
}

void fill(Canvas& c, const Part& part, cv::Vec3f bgr, Shade shade, int id, float shine, float alpha) {
  const cv::Rect r = part.rect & cv::Rect(0, 0, c.img.cols, c.img.rows);
  if (r.empty()) return;
  const Light& L = c.light;
  const float cx = part.rect.x + part.rect.width * 0.5f;
  const float cy = part.rect.y + part.rect.height * 0.5f;
  const float hw = std::max(1.0f, part.rect.width * 0.5f);
  const float hh = std::max(1.0f, part.rect.height * 0.5f);
  for (int y = r.y; y < r.y + r.height; ++y) {
    const std::uint8_t* m = part.mask.ptr<std::uint8_t>(y - part.rect.y);
    cv::Vec3b* px = c.img.ptr<cv::Vec3b>(y);
    std::int16_t* idp = c.ids.ptr<std::int16_t>(y);
    const float v = (y + 0.5f - cy) / hh;
    for (int x = r.x; x < r.x + r.width; ++x) {
      const int mv = m[x - part.rect.x];
      if (mv == 0) continue;
      const float u = (x + 0.5f - cx) / hw;
      float k = 1, spec = 0, a = alpha;
      switch (shade) {
        case Shade::kFlat:
          k = 0.92f - 0.10f * v;
          break;
        case Shade::kMatte:
          k = L.ambient + L.diffuse * (0.75f - 0.1f * v + 0.12f * u * L.lx);
          break;
        case Shade::kCylinder: {
          const float uu = std::clamp(u, -1.0f, 1.0f);
          const float nz = std::sqrt(std::max(0.0f, 1 - uu * uu));
          const float d = std::max(0.0f, uu * L.lx + nz * L.lz);
          k = L.ambient + L.diffuse * d;
          spec = shine * std::pow(std::max(0.0f, uu * L.lx * 0.5f + nz * 0.5f + 0.5f * L.lz), 24.0f);
          break;
        }
        case Shade::kSphere: {
          const float rr = std::min(1.0f, u * u + v * v);
          const float nz = std::sqrt(1 - rr);
          const float d = std::max(0.0f, u * L.lx + v * L.ly + nz * L.lz);
          k = L.ambient * 0.8f + L.diffuse * d;
          const float hx = L.lx * 0.5f, hy = L.ly * 0.5f, hz = L.lz * 0.5f + 0.5f;
          const float hn = std::sqrt(hx * hx + hy * hy + hz * hz);
          spec = shine * std::pow(std::max(0.0f, (u * hx + v * hy + nz * hz) / hn), 30.0f);
          break;
        }
        case Shade::kGlass: {
          const float uu = std::clamp(u, -1.0f, 1.0f);
          k = 1.0f;
          a = alpha * (0.55f + 0.4f * uu * uu);
          spec = shine * std::exp(-std::pow((uu + 0.45f * (L.lx < 0 ? 1 : -1)) * 7.0f, 2.0f));
          break;
        }
      }
      a *= mv / 255.0f;
      cv::Vec3b& p = px[x];
      for (int ch = 0; ch < 3; ++ch) {
        const float col = std::min(255.0f, bgr[ch] * k + 255.0f * spec);
        p[ch] = cv::saturate_cast<std::uint8_t>(p[ch] * (1 - a) + col * a);
      }
      if (id >= 0 && mv >= 128)
        idp[x] = static_cast<std::int16_t>(id + 1);
      else if (id < 0 && mv >= 128 && alpha >= 0.99f)
        idp[x] = 0;
    }
  }
}

void shadow(Canvas& c, cv::Point2f centre, cv::Size2f axes, float strength) {
  const Part p = ellipse_part(centre, axes);
  cv::Mat1b blurred;
  cv::GaussianBlur(p.mask, blurred, cv::Size(0, 0), std::max(1.0, axes.height * 0.35));
  const cv::Rect r = p.rect & cv::Rect(0, 0, c.img.cols, c.img.rows);
  for (int y = r.y; y < r.y + r.height; ++y)
    for (int x = r.x; x < r.x + r.width; ++x) {
      const float a = strength * blurred(y - p.rect.y, x - p.rect.x) / 255.0f;
      cv::Vec3b& px = c.img(y, x);
      for (int ch = 0; ch < 3; ++ch) px[ch] = cv::saturate_cast<std::uint8_t>(px[ch] * (1 - a));
    }
}

void line(Canvas& c, cv::Point2f a, cv::Point2f b, cv::Vec3f bgr, float thickness, int id) {
  cv::line(c.img, fx(a), fx(b), cv::Scalar(bgr[0], bgr[1], bgr[2]), std::max(1, cvRound(thickness)),
           cv::LINE_AA, kShift);
  if (id >= 0)
    cv::line(c.ids, fx(a), fx(b), cv::Scalar(id + 1), std::max(1, cvRound(thickness)), cv::LINE_8, kShift);
}

}  // namespace aben::sim::paint
