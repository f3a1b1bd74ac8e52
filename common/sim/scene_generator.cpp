#include "aben/sim/scene_generator.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <set>
#include <stdexcept>

#include "aben/sim/paint.hpp"
#include "aben/sim/rng.hpp"
#include "aben/sim/vocabulary.hpp"

namespace aben::sim {
namespace {

using paint::Canvas;
using paint::Part;
using paint::Shade;
using V3 = cv::Vec3f;
using P2 = cv::Point2f;

// Base colours in BGR.
V3 colour_bgr(const std::string& name) {
  static const std::map<std::string, V3> m = {
      {"red", {40, 38, 205}},     {"green", {60, 165, 55}},   {"blue", {200, 95, 35}},
      {"yellow", {35, 210, 235}}, {"white", {238, 238, 236}}, {"black", {38, 38, 42}},
      {"pink", {185, 140, 245}},  {"purple", {150, 55, 125}}, {"gray", {140, 140, 138}},
      {"brown", {40, 78, 135}},   {"orange", {20, 130, 240}}, {"wooden", {70, 120, 170}},
      {"metal", {178, 176, 170}},
  };
  const auto it = m.find(name);
  if (it == m.end()) throw std::invalid_argument("scene generator: no colour for '" + name + "'");
  return it->second;
}

V3 jitter(V3 c, Rng& rng, float amount) {
  const float k = static_cast<float>(rng.uniform(1 - amount, 1 + amount));
  V3 out;
  for (int i = 0; i < 3; ++i)
    out[i] = std::clamp(c[i] * k + static_cast<float>(rng.uniform(-8, 8)), 0.0f, 255.0f);
  return out;
}

struct Surface {
  int furniture = 0;
  int level = 0;
  float x0 = 0, x1 = 0;  // usable front edge
  float y_front = 0, y_back = 0;
  float max_h = 0;  // tallest object that fits, px
};

// Collects the union of painted parts of one item, to return its box.
struct Item {
  Canvas& c;
  int id;
  cv::Rect bounds;
  void fill(const Part& p, V3 col, Shade sh, float shine = 0, float alpha = 1) {
    paint::fill(c, p, col, sh, id, shine, alpha);
    const cv::Rect br = cv::boundingRect(p.mask);
    if (br.width > 0 && br.height > 0) {
      const cv::Rect r(br.x + p.rect.x, br.y + p.rect.y, br.width, br.height);
      bounds = bounds.empty() ? r : (bounds | r);
    }
  }
  void line(P2 a, P2 b, V3 col, float t) {
    paint::line(c, a, b, col, t, id);
    const cv::Rect r(cv::Point(cvFloor(std::min(a.x, b.x) - t / 2), cvFloor(std::min(a.y, b.y) - t / 2)),
                     cv::Point(cvCeil(std::max(a.x, b.x) + t / 2), cvCeil(std::max(a.y, b.y) + t / 2)));
    bounds = bounds.empty() ? r : (bounds | r);
  }
};

// The renderer's tables must cover the vocabulary exactly: a kind without a row could not be
// drawn, a row without a kind would never be.
template <typename Table>
void require_one_row_per_label(const Table& table, const std::vector<std::string>& labels, const char* what) {
  for (const auto& label : labels)
    if (!table.count(label))
      throw std::logic_error(std::string("scene generator: no row for the ") + what + " '" + label + "'");
  if (table.size() != labels.size())
    throw std::logic_error(std::string("scene generator: a ") + what + " row outside the vocabulary");
}

// ---------------------------------------------------------------- objects
// Objects are drawn a little larger than life, so that small things stay recognisable.
constexpr float kObjectScale = 1.3f;

// Where an object stands: bottom centre (cx, by), w x h pixels, left edge x0 and top row.
// The painters unpack it with structured bindings; a lambda that draws with them copies the ones
// it uses (init-captures): clang before 16 cannot capture a structured binding (P1091, C++20).
struct Stance {
  float cx, by, w, h, x0, top;
};
Stance stance_at(float cx, float by, float w, float h) { return {cx, by, w, h, cx - w / 2, by - h}; }

// Label and detail colours the painters share (BGR).
const V3 kWhite = {235, 235, 232}, kDark = {35, 35, 38};

// One painter per object kind, each drawing the object standing at `at` in colour `col`.
void paint_bottle(Item& it, V3 col, const Stance& at, Rng& rng) {
  const auto& [cx, by, w, h, x0, top] = at;
  const float bw = w, nw = w * 0.36f;
  it.fill(paint::rect_part(x0, top + h * 0.36f, bw, h * 0.64f, w * 0.18f), col, Shade::kCylinder, 0.5f);
  it.fill(paint::poly_part({{x0 + w * 0.06f, top + h * 0.40f},
                            {cx - nw / 2, top + h * 0.17f},
                            {cx + nw / 2, top + h * 0.17f},
                            {x0 + w * 0.94f, top + h * 0.40f}}),
          col, Shade::kCylinder, 0.5f);
  it.fill(paint::rect_part(cx - nw / 2, top + h * 0.08f, nw, h * 0.11f), col, Shade::kCylinder, 0.4f);
  it.fill(paint::rect_part(cx - nw * 0.6f, top, nw * 1.2f, h * 0.09f, 1), rng.bernoulli(0.5) ? kWhite : kDark,
          Shade::kCylinder, 0.2f);
  it.fill(paint::rect_part(x0 + 0.5f, top + h * 0.55f, bw - 1, h * 0.2f), paint::mix(col, kWhite, 0.75f),
          Shade::kCylinder, 0.1f);
}

void paint_can(Item& it, V3 col, const Stance& at, Rng&) {
  const auto& [cx, by, w, h, x0, top] = at;
  it.fill(paint::rect_part(x0, top + w * 0.12f, w, h - w * 0.2f), col, Shade::kCylinder, 0.7f);
  it.fill(paint::rect_part(x0, top + h * 0.45f, w, h * 0.14f), paint::mix(col, kWhite, 0.8f),
          Shade::kCylinder, 0.3f);
  it.fill(paint::ellipse_part({cx, by - w * 0.1f}, {w / 2, w * 0.1f}), paint::scale(col, 0.8f),
          Shade::kCylinder);
  it.fill(paint::ellipse_part({cx, top + w * 0.12f}, {w / 2, w * 0.12f}), {185, 185, 188}, Shade::kSphere,
          0.3f);
}

void paint_cup(Item& it, V3 col, const Stance& at, Rng&) {
  const auto& [cx, by, w, h, x0, top] = at;
  const float bw = w * 0.78f, bx = x0;
  it.fill(paint::make_part(
              cv::Rect(cvFloor(bx + bw * 0.6f), cvFloor(top), cvCeil(w * 0.5f) + 2, cvCeil(h) + 2),
              [&, top = top, h = h, w = w](cv::Mat1b& m, P2 o) {
                cv::ellipse(m, cv::Point(cvRound(bx + bw * 0.9f - o.x), cvRound(top + h * 0.48f - o.y)),
                            cv::Size(std::max(1, cvRound(w * 0.17f)), std::max(1, cvRound(h * 0.24f))), 0,
                            -90, 90, cv::Scalar(255), std::max(1, cvRound(w * 0.08f)), cv::LINE_AA);
              }),
          col, Shade::kMatte);
  it.fill(paint::poly_part({{bx, top + h * 0.08f},
                            {bx + bw, top + h * 0.08f},
                            {bx + bw * 0.88f, by - h * 0.06f},
                            {bx + bw * 0.7f, by},
                            {bx + bw * 0.3f, by},
                            {bx + bw * 0.12f, by - h * 0.06f}}),
          col, Shade::kCylinder, 0.35f);
  it.fill(paint::ellipse_part({bx + bw / 2, top + h * 0.08f}, {bw / 2, h * 0.09f}), paint::scale(col, 0.55f),
          Shade::kFlat);
}

void paint_glass(Item& it, V3 col, const Stance& at, Rng&) {
  const auto& [cx, by, w, h, x0, top] = at;
  it.fill(paint::poly_part({{x0, top}, {x0 + w, top}, {x0 + w * 0.9f, by}, {x0 + w * 0.1f, by}}), col,
          Shade::kGlass, 0.8f, 0.75f);
  it.fill(paint::ellipse_part({cx, top}, {w / 2, h * 0.05f}), paint::mix(col, kWhite, 0.5f), Shade::kFlat, 0,
          0.7f);
  it.fill(paint::rect_part(x0 + w * 0.12f, by - h * 0.12f, w * 0.76f, h * 0.1f), paint::scale(col, 0.8f),
          Shade::kGlass, 0.3f, 0.8f);
}

void paint_bowl(Item& it, V3 col, const Stance& at, Rng&) {
  const auto& [cx, by, w, h, x0, top] = at;
  it.fill(paint::make_part(cv::Rect(cvFloor(x0) - 1, cvFloor(top) - 1, cvCeil(w) + 3, cvCeil(h) + 3),
                           [&, cx = cx, top = top, h = h, w = w](cv::Mat1b& m, P2 o) {
                             cv::ellipse(m, cv::Point(cvRound(cx - o.x), cvRound(top + h * 0.2f - o.y)),
                                         cv::Size(cvRound(w / 2), cvRound(h * 0.8f)), 0, 0, 180,
                                         cv::Scalar(255), cv::FILLED, cv::LINE_AA);
                           }),
          col, Shade::kSphere, 0.4f);
  it.fill(paint::ellipse_part({cx, top + h * 0.2f}, {w / 2, h * 0.2f}), paint::scale(col, 0.6f),
          Shade::kFlat);
  it.fill(paint::ellipse_part({cx, top + h * 0.24f}, {w * 0.44f, h * 0.14f}), paint::scale(col, 0.45f),
          Shade::kFlat);
}

void paint_apple(Item& it, V3 col, const Stance& at, Rng&) {
  const auto& [cx, by, w, h, x0, top] = at;
  it.fill(paint::ellipse_part({cx, by - h * 0.46f}, {w / 2, h * 0.46f}), col, Shade::kSphere, 0.5f);
  it.line({cx, top + h * 0.12f}, {cx + w * 0.06f, top - h * 0.05f}, {30, 60, 90}, std::max(1.5f, w * 0.07f));
  it.fill(paint::ellipse_part({cx + w * 0.18f, top + h * 0.02f}, {w * 0.16f, w * 0.07f}, -25), {40, 140, 50},
          Shade::kFlat);
}

void paint_banana(Item& it, V3 col, const Stance& at, Rng&) {
  const auto& [cx, by, w, h, x0, top] = at;
  std::vector<P2> pts;
  for (int k = 0; k <= 12; ++k) {
    const float t = k / 12.0f, xx = x0 + w * t;
    pts.push_back({xx, by - h * (0.25f + 0.75f * std::pow(std::abs(2 * t - 1), 1.6f))});
  }
  for (int k = 12; k >= 0; --k) {
    const float t = k / 12.0f, xx = x0 + w * t;
    pts.push_back({xx, by - h * 0.6f * std::pow(std::abs(2 * t - 1), 1.8f)});
  }
  it.fill(paint::poly_part(pts), col, Shade::kCylinder, 0.2f);
  it.line({x0 + 1, by - h * 0.95f}, {x0 + w * 0.05f, by - h * 0.75f}, {30, 50, 70},
          std::max(1.5f, h * 0.12f));
}

void paint_lemon(Item& it, V3 col, const Stance& at, Rng&) {
  const auto& [cx, by, w, h, x0, top] = at;
  it.fill(paint::ellipse_part({cx, by - h / 2}, {w / 2, h / 2}), col, Shade::kSphere, 0.45f);
  it.fill(paint::ellipse_part({x0 + w * 0.04f, by - h / 2}, {w * 0.08f, h * 0.12f}), paint::scale(col, 0.85f),
          Shade::kFlat);
  it.fill(paint::ellipse_part({x0 + w * 0.96f, by - h / 2}, {w * 0.08f, h * 0.12f}), paint::scale(col, 0.85f),
          Shade::kFlat);
}

void paint_teddy_bear(Item& it, V3 col, const Stance& at, Rng&) {
  const auto& [cx, by, w, h, x0, top] = at;
  const V3 light = paint::mix(col, kWhite, 0.45f);
  it.fill(paint::ellipse_part({cx - w * 0.28f, by - h * 0.1f}, {w * 0.2f, h * 0.11f}), col, Shade::kSphere);
  it.fill(paint::ellipse_part({cx + w * 0.28f, by - h * 0.1f}, {w * 0.2f, h * 0.11f}), col, Shade::kSphere);
  it.fill(paint::ellipse_part({cx, by - h * 0.33f}, {w * 0.33f, h * 0.27f}), col, Shade::kSphere, 0.1f);
  it.fill(paint::ellipse_part({cx, by - h * 0.3f}, {w * 0.18f, h * 0.16f}), light, Shade::kSphere);
  it.fill(paint::ellipse_part({cx - w * 0.38f, by - h * 0.42f}, {w * 0.12f, h * 0.15f}, 30), col,
          Shade::kSphere);
  it.fill(paint::ellipse_part({cx + w * 0.38f, by - h * 0.42f}, {w * 0.12f, h * 0.15f}, -30), col,
          Shade::kSphere);
  it.fill(paint::ellipse_part({cx - w * 0.25f, top + h * 0.1f}, {w * 0.11f, w * 0.11f}), col, Shade::kSphere);
  it.fill(paint::ellipse_part({cx + w * 0.25f, top + h * 0.1f}, {w * 0.11f, w * 0.11f}), col, Shade::kSphere);
  it.fill(paint::ellipse_part({cx, top + h * 0.25f}, {w * 0.3f, h * 0.2f}), col, Shade::kSphere, 0.1f);
  it.fill(paint::ellipse_part({cx, top + h * 0.31f}, {w * 0.12f, h * 0.08f}), light, Shade::kSphere);
  it.fill(paint::ellipse_part({cx, top + h * 0.28f}, {w * 0.04f, h * 0.025f}), kDark, Shade::kFlat);
  it.fill(paint::ellipse_part({cx - w * 0.1f, top + h * 0.2f}, {w * 0.035f, w * 0.035f}), kDark,
          Shade::kFlat);
  it.fill(paint::ellipse_part({cx + w * 0.1f, top + h * 0.2f}, {w * 0.035f, w * 0.035f}), kDark,
          Shade::kFlat);
}

void paint_toy_car(Item& it, V3 col, const Stance& at, Rng&) {
  const auto& [cx, by, w, h, x0, top] = at;
  it.fill(paint::rect_part(x0, by - h * 0.75f, w, h * 0.5f, h * 0.15f), col, Shade::kMatte, 0.3f);
  it.fill(paint::poly_part({{x0 + w * 0.22f, by - h * 0.72f},
                            {x0 + w * 0.32f, top},
                            {x0 + w * 0.7f, top},
                            {x0 + w * 0.82f, by - h * 0.72f}}),
          col, Shade::kMatte);
  it.fill(paint::poly_part({{x0 + w * 0.29f, by - h * 0.74f},
                            {x0 + w * 0.36f, top + h * 0.1f},
                            {x0 + w * 0.66f, top + h * 0.1f},
                            {x0 + w * 0.75f, by - h * 0.74f}}),
          {225, 200, 170}, Shade::kGlass, 0.6f, 0.9f);
  for (float wx : {0.24f, 0.76f}) {
    it.fill(paint::ellipse_part({x0 + w * wx, by - h * 0.2f}, {h * 0.2f, h * 0.2f}), {30, 30, 30},
            Shade::kSphere);
    it.fill(paint::ellipse_part({x0 + w * wx, by - h * 0.2f}, {h * 0.08f, h * 0.08f}), {170, 170, 170},
            Shade::kFlat);
  }
}

void paint_ball(Item& it, V3 col, const Stance& at, Rng&) {
  const auto& [cx, by, w, h, x0, top] = at;
  const float r = std::min(w, h) / 2;
  it.fill(paint::ellipse_part({cx, by - r}, {r, r}), col, Shade::kSphere, 0.6f);
  const V3 stripe = col == colour_bgr("white") ? V3{60, 60, 200} : kWhite;
  it.fill(paint::make_part(
              cv::Rect(cvFloor(cx - r) - 1, cvFloor(by - 2 * r) - 1, cvCeil(2 * r) + 3, cvCeil(2 * r) + 3),
              [&, cx = cx, by = by](cv::Mat1b& m, P2 o) {
                cv::ellipse(m, cv::Point(cvRound(cx - o.x), cvRound(by - r - o.y)),
                            cv::Size(cvRound(r * 0.95f), cvRound(r * 0.35f)), 15, 0, 360, cv::Scalar(255),
                            std::max(1, cvRound(r * 0.16f)), cv::LINE_AA);
              }),
          stripe, Shade::kSphere, 0.3f);
}

void paint_rubber_duck(Item& it, V3 col, const Stance& at, Rng&) {
  const auto& [cx, by, w, h, x0, top] = at;
  it.fill(paint::ellipse_part({cx, by - h * 0.3f}, {w * 0.46f, h * 0.3f}), col, Shade::kSphere, 0.4f);
  it.fill(paint::ellipse_part({cx - w * 0.12f, top + h * 0.3f}, {w * 0.22f, h * 0.26f}), col, Shade::kSphere,
          0.4f);
  it.fill(paint::poly_part({{cx - w * 0.32f, top + h * 0.28f},
                            {cx - w * 0.52f, top + h * 0.36f},
                            {cx - w * 0.32f, top + h * 0.44f}}),
          colour_bgr("orange"), Shade::kFlat);
  it.fill(paint::ellipse_part({cx - w * 0.17f, top + h * 0.22f}, {w * 0.035f, w * 0.035f}), kDark,
          Shade::kFlat);
  it.fill(paint::ellipse_part({cx + w * 0.18f, by - h * 0.33f}, {w * 0.2f, h * 0.12f}, -20),
          paint::scale(col, 0.85f), Shade::kSphere);
}

void paint_box(Item& it, V3 col, const Stance& at, Rng&) {
  const auto& [cx, by, w, h, x0, top] = at;
  const float d = w * 0.18f;
  it.fill(paint::poly_part({{x0, top + d}, {x0 + d, top}, {x0 + w, top}, {x0 + w - d, top + d}}),
          paint::scale(col, 1.1f), Shade::kFlat);
  it.fill(paint::poly_part({{x0 + w - d, top + d}, {x0 + w, top}, {x0 + w, by - d}, {x0 + w - d, by}}),
          paint::scale(col, 0.7f), Shade::kFlat);
  it.fill(paint::rect_part(x0, top + d, w - d, h - d), col, Shade::kMatte);
  it.fill(paint::rect_part(x0 + (w - d) * 0.45f, top + d, (w - d) * 0.1f, h - d),
          paint::mix(col, {120, 170, 200}, 0.5f), Shade::kFlat);
}

void paint_book(Item& it, V3 col, const Stance& at, Rng&) {
  const auto& [cx, by, w, h, x0, top] = at;
  it.fill(paint::rect_part(x0 + w * 0.85f, top + h * 0.02f, w * 0.15f, h * 0.98f), {225, 232, 238},
          Shade::kFlat);
  it.fill(paint::rect_part(x0, top, w * 0.88f, h), col, Shade::kMatte);
  it.fill(paint::rect_part(x0, top, w * 0.1f, h), paint::scale(col, 0.7f), Shade::kFlat);
  it.fill(paint::rect_part(x0 + w * 0.22f, top + h * 0.18f, w * 0.55f, h * 0.12f),
          paint::mix(col, kWhite, 0.7f), Shade::kFlat);
}

void paint_sponge(Item& it, V3 col, const Stance& at, Rng&) {
  const auto& [cx, by, w, h, x0, top] = at;
  const V3 scrub = col == colour_bgr("green") ? V3{30, 90, 30} : V3{50, 130, 50};
  it.fill(paint::rect_part(x0, top + h * 0.35f, w, h * 0.65f, 2), col, Shade::kMatte);
  it.fill(paint::rect_part(x0, top, w, h * 0.38f, 2), scrub, Shade::kMatte);
  for (int k = 0; k < 6; ++k)
    it.fill(paint::ellipse_part({x0 + w * (0.12f + 0.15f * k), by - h * 0.3f}, {1.0f, 1.0f}),
            paint::scale(col, 0.7f), Shade::kFlat);
}

void paint_sprayer(Item& it, V3 col, const Stance& at, Rng& rng) {
  const auto& [cx, by, w, h, x0, top] = at;
  it.fill(paint::rect_part(x0 + w * 0.1f, top + h * 0.35f, w * 0.8f, h * 0.65f, w * 0.2f), col,
          Shade::kCylinder, 0.4f);
  it.fill(paint::rect_part(cx - w * 0.15f, top + h * 0.22f, w * 0.3f, h * 0.15f), col, Shade::kCylinder);
  const V3 head = rng.bernoulli(0.5) ? kWhite : kDark;
  it.fill(paint::poly_part({{cx - w * 0.25f, top + h * 0.24f},
                            {cx - w * 0.3f, top + h * 0.05f},
                            {cx + w * 0.05f, top},
                            {cx + w * 0.5f, top + h * 0.04f},
                            {cx + w * 0.5f, top + h * 0.1f},
                            {cx + w * 0.2f, top + h * 0.12f},
                            {cx + w * 0.2f, top + h * 0.24f}}),
          head, Shade::kMatte);
  it.fill(paint::rect_part(cx - w * 0.05f, top + h * 0.12f, w * 0.1f, h * 0.12f), head, Shade::kFlat);
}

// The renderer's side of an object kind: its real-life size and its painter. The kinds are
// those of object_kinds(); kind_specs() checks that every one of them has a row.
using ObjectPainter = void (*)(Item&, V3 col, const Stance& at, Rng& rng);
struct KindSpec {
  float w_cm, h_cm;
  ObjectPainter paint;
};
const std::map<std::string, KindSpec, std::less<>>& kind_specs() {
  static const std::map<std::string, KindSpec, std::less<>> m = [] {
    std::map<std::string, KindSpec, std::less<>> specs = {
        {"bottle", {7, 24, paint_bottle}},
        {"can", {6.6f, 12, paint_can}},
        {"cup", {10, 9, paint_cup}},
        {"glass", {7, 13, paint_glass}},
        {"bowl", {15, 7, paint_bowl}},
        {"apple", {8, 8, paint_apple}},
        {"banana", {18, 6, paint_banana}},
        {"lemon", {8, 6, paint_lemon}},
        {"teddy bear", {17, 22, paint_teddy_bear}},
        {"toy car", {15, 7.5f, paint_toy_car}},
        {"ball", {11, 11, paint_ball}},
        {"rubber duck", {11, 10, paint_rubber_duck}},
        {"box", {16, 12, paint_box}},
        {"book", {15, 21, paint_book}},
        {"sponge", {11, 5, paint_sponge}},
        {"sprayer", {10, 25, paint_sprayer}},
    };
    require_one_row_per_label(specs, object_kinds(), "object kind");
    return specs;
  }();
  return m;
}

// ---------------------------------------------------------------- furniture
struct Geometry {
  float s;        // px per cm of this piece
  float x, base;  // left edge and floor contact row
  float w, h;     // px
  float horizon;  // row of the eye level
};

float top_depth(const Geometry& g, float y_front, float depth_cm) {
  const float d = (y_front - g.horizon) * 0.28f * depth_cm / 45.0f;
  return std::clamp(d, 0.0f, 70.0f);
}

V3 finish_colour(const std::string& finish, Rng& rng) { return jitter(colour_bgr(finish), rng, 0.06f); }

// Draws wood grain over a part.
void grain(Canvas& c, const cv::Rect& r, V3 col, Rng& rng) {
  const int lines = std::max(2, r.height / 6);
  for (int k = 0; k < lines; ++k) {
    const float y = r.y + rng.uniform(0, r.height);
    const float amp = static_cast<float>(rng.uniform(0.5, 2.0));
    const float ph = static_cast<float>(rng.uniform(0, 6.28));
    std::vector<cv::Point> pts;
    for (int x = r.x; x <= r.x + r.width; x += 6)
      pts.emplace_back(x, cvRound(y + amp * std::sin(ph + x * 0.05f)));
    cv::Mat roi = c.img;
    cv::polylines(roi, pts, false, cv::Scalar(col[0] * 0.78, col[1] * 0.78, col[2] * 0.8), 1, cv::LINE_AA);
  }
}

// A horizontal surface: front edge of thickness `th` at row y (top of the edge), top face above.
// Returns the row of the back edge.
float slab(Item& it, const Geometry& g, float x0, float x1, float y, float th, float depth_cm, V3 col,
           const std::string& finish, Rng& rng) {
  const float d = top_depth(g, y, depth_cm);
  const float vp = g.x + g.w / 2;
  const float inset = d * 0.15f;
  const float bx0 = x0 + inset * (x0 < vp ? 1 : -1) * 0.5f + inset * 0.5f, bx1 = x1 - inset;
  if (d > 0.5f)
    it.fill(paint::poly_part({{x0, y}, {bx0, y - d}, {bx1, y - d}, {x1, y}}), paint::scale(col, 1.08f),
            Shade::kMatte, finish == "metal" ? 0.25f : 0.0f);
  const Shade sh = finish == "metal" ? Shade::kCylinder : Shade::kFlat;
  it.fill(paint::rect_part(x0, y, x1 - x0, th), paint::scale(col, 0.82f), sh,
          finish == "metal" ? 0.4f : 0.0f);
  if (finish == "wooden" && th > 3)
    grain(it.c, cv::Rect(cvRound(x0), cvRound(y), cvRound(x1 - x0), cvRound(th)), col, rng);
  return y - d;
}

// Rows of the front edges of `levels` evenly spaced shelves, the first at `top_y`, the last
// `span` px lower.
std::vector<float> level_rows(float top_y, float span, int levels) {
  std::vector<float> hy(static_cast<std::size_t>(levels));
  for (int k = 0; k < levels; ++k)
    hy[static_cast<std::size_t>(k)] = top_y + span * static_cast<float>(k) / static_cast<float>(levels - 1);
  return hy;
}

// One painter per furniture kind: it draws the piece of geometry `g` in finish colour `col`
// and returns the surfaces objects can stand on, top first.
std::vector<Surface> paint_shelf(Item& it, const Furniture& f, const Geometry& g, V3 col, Rng& rng) {
  std::vector<Surface> out;
  const float s = g.s, x = g.x, W = g.w, H = g.h, base = g.base;
  const float top_y = base - H;
  const float t = 3 * s, th = 2.5f * s;
  const std::vector<float> hy = level_rows(top_y, H - 8 * s, f.levels);
  // the back panel: darker than the frame, but never black on black
  it.fill(paint::rect_part(x + t, top_y + th, W - 2 * t, H - th - 2),
          paint::mix(paint::scale(col, 0.62f), V3{120, 118, 115}, f.finish == "black" ? 0.45f : 0.15f),
          Shade::kMatte);
  it.fill(paint::rect_part(x, top_y, t, H), paint::scale(col, 0.9f), Shade::kFlat);
  it.fill(paint::rect_part(x + W - t, top_y, t, H), paint::scale(col, 0.85f), Shade::kFlat);
  it.fill(paint::rect_part(x + t, base - 8 * s + th, W - 2 * t, 8 * s - th), paint::scale(col, 0.75f),
          Shade::kFlat);
  for (int k = 0; k < f.levels; ++k) {
    const float y = hy[static_cast<std::size_t>(k)];
    const bool top = k == 0;
    const float x0 = top ? x : x + t, x1 = top ? x + W : x + W - t;
    const float yb = slab(it, g, x0, x1, y, th, 30, col, f.finish, rng);
    const float room = top ? y - 6 : (y - hy[static_cast<std::size_t>(k - 1)] - th - 3 * s);
    out.push_back(Surface{f.id, k, x + t + 2, x + W - t - 2, y,
                          std::max(yb, top ? yb : hy[static_cast<std::size_t>(k - 1)] + th), room});
  }
  return out;
}

std::vector<Surface> paint_wagon(Item& it, const Furniture& f, const Geometry& g, V3 col, Rng& rng) {
  std::vector<Surface> out;
  const float s = g.s, x = g.x, W = g.w, H = g.h, base = g.base;
  const float top_y = base - H;
  const float post = 2.6f * s, th = 3 * s, wheel = 3.5f * s;
  const std::vector<float> hy = level_rows(top_y, H - 16 * s, f.levels);
  const V3 frame = f.finish == "metal" ? col : paint::mix(col, colour_bgr("metal"), 0.3f);
  for (int k = 0; k < f.levels; ++k) {
    const float y = hy[static_cast<std::size_t>(k)];
    const float yb = slab(it, g, x + post, x + W - post, y, th, 40, col, f.finish, rng);
    const float room = k == 0 ? y - 6 : (y - hy[static_cast<std::size_t>(k - 1)] - th - 3 * s);
    out.push_back(Surface{f.id, k, x + post + 2, x + W - post - 2, y,
                          k == 0 ? yb : std::max(yb, hy[static_cast<std::size_t>(k - 1)] + th), room});
  }
  it.fill(paint::rect_part(x, top_y - 2 * s, post, H - wheel), frame, Shade::kCylinder, 0.6f);
  it.fill(paint::rect_part(x + W - post, top_y - 2 * s, post, H - wheel), frame, Shade::kCylinder, 0.6f);
  for (float wx : {x + post / 2, x + W - post / 2}) {
    it.fill(paint::ellipse_part({wx, base - wheel}, {wheel, wheel}), {30, 30, 32}, Shade::kSphere, 0.2f);
    it.fill(paint::ellipse_part({wx, base - wheel}, {wheel * 0.35f, wheel * 0.35f}), {150, 150, 150},
            Shade::kFlat);
  }
  return out;
}

// A desk's drawer block on one side (`drawers_left`) and its one leg on the other.
void paint_desk_body(Item& it, const Furniture& f, const Geometry& g, V3 col, float th, float leg,
                     bool drawers_left) {
  const float s = g.s, x = g.x, W = g.w, H = g.h;
  const float top_y = g.base - H;
  const V3 legc = paint::scale(col, 0.75f);
  const float dw = W * 0.36f;
  const float dx = drawers_left ? x + 1.5f * s : x + W - dw - 1.5f * s;
  it.fill(paint::rect_part(x + leg, top_y + th, W - 2 * leg, H * 0.45f), paint::scale(col, 0.55f),
          Shade::kFlat);
  it.fill(paint::rect_part(dx, top_y + th, dw, H - th), paint::scale(col, 0.9f), Shade::kMatte);
  for (int k = 0; k < 3; ++k) {
    const float dy = top_y + th + (H - th) * k / 3.0f;
    it.line({dx + 2, dy + 1}, {dx + dw - 2, dy + 1}, paint::scale(col, 0.55f), std::max(1.0f, s * 0.6f));
    it.fill(paint::rect_part(dx + dw * 0.4f, dy + (H - th) / 6 - s, dw * 0.2f, 1.8f * s, 1), {170, 170, 175},
            Shade::kCylinder, 0.5f);
  }
  const float lx = drawers_left ? x + W - leg - 1.5f * s : x + 1.5f * s;
  it.fill(paint::rect_part(lx, top_y + th, leg, H - th), legc, Shade::kCylinder,
          f.finish == "metal" ? 0.5f : 0.1f);
}

// A table, or a desk (a table with a drawer block).
std::vector<Surface> paint_table(Item& it, const Furniture& f, const Geometry& g, V3 col, Rng& rng) {
  const float s = g.s, x = g.x, W = g.w, H = g.h;
  const float top_y = g.base - H;
  const float th = 4 * s, leg = 4.5f * s;
  const V3 legc = paint::scale(col, 0.75f);
  it.fill(paint::rect_part(x + 5 * s, top_y + th, leg * 0.8f, H - th - 5 * s), paint::scale(legc, 0.7f),
          Shade::kFlat);
  it.fill(paint::rect_part(x + W - 5 * s - leg * 0.8f, top_y + th, leg * 0.8f, H - th - 5 * s),
          paint::scale(legc, 0.7f), Shade::kFlat);
  const bool drawers_left = rng.bernoulli(0.5);  // drawn for tables too, so both kinds draw alike
  if (f.kind == "desk") {
    paint_desk_body(it, f, g, col, th, leg, drawers_left);
  } else {
    it.fill(paint::rect_part(x + 1.5f * s, top_y + th, leg, H - th), legc, Shade::kCylinder, 0.1f);
    it.fill(paint::rect_part(x + W - leg - 1.5f * s, top_y + th, leg, H - th), legc, Shade::kCylinder, 0.1f);
  }
  const float yb = slab(it, g, x, x + W, top_y, th, 55, col, f.finish, rng);
  return {Surface{f.id, 0, x + 3 * s, x + W - 3 * s, top_y, yb, top_y - 6}};
}

std::vector<Surface> paint_cabinet(Item& it, const Furniture& f, const Geometry& g, V3 col, Rng& rng) {
  const float s = g.s, x = g.x, W = g.w, H = g.h, base = g.base;
  const float top_y = base - H;
  const float th = 3 * s;
  it.fill(paint::rect_part(x, top_y + th, W, H - th), col, Shade::kMatte);
  it.fill(paint::rect_part(x, base - 7 * s, W, 7 * s), paint::scale(col, 0.6f), Shade::kFlat);
  const int doors = W > 85 * s ? 3 : 2;
  for (int k = 1; k < doors; ++k)
    it.line({x + W * k / doors, top_y + th + 2}, {x + W * k / doors, base - 7 * s}, paint::scale(col, 0.55f),
            std::max(1.0f, 0.5f * s));
  for (int k = 0; k < doors; ++k) {
    const float hx = x + W * (k + 0.5f) / doors + (k % 2 == 0 ? 1 : -1) * W * 0.12f / doors;
    it.fill(paint::rect_part(hx - 0.8f * s, top_y + th + 8 * s, 1.6f * s, 9 * s, 1), {175, 175, 180},
            Shade::kCylinder, 0.6f);
  }
  if (f.finish == "wooden")
    grain(it.c, cv::Rect(cvRound(x), cvRound(top_y + th), cvRound(W), cvRound(H - 10 * s)), col, rng);
  const float yb = slab(it, g, x - s, x + W + s, top_y, th, 45, col, f.finish, rng);
  return {Surface{f.id, 0, x + 3 * s, x + W - 3 * s, top_y, yb, top_y - 6}};
}

std::vector<Surface> paint_sofa(Item& it, const Furniture& f, const Geometry& g, V3 col, Rng&) {
  const float s = g.s, x = g.x, W = g.w, H = g.h, base = g.base;
  const float top_y = base - H;
  const float arm = 14 * s, seat_y = base - 44 * s;
  const float back_bottom = top_depth(g, seat_y, 55);
  const float yb = seat_y - std::max(back_bottom, 6 * s);
  it.fill(paint::rect_part(x + arm * 0.6f, top_y, W - 1.2f * arm, yb - top_y + 4 * s, 5 * s),
          paint::scale(col, 0.85f), Shade::kMatte);
  it.fill(paint::rect_part(x + arm * 0.8f, yb, W - 1.6f * arm, seat_y - yb + 2, 2 * s),
          paint::scale(col, 1.05f), Shade::kMatte);
  it.fill(paint::rect_part(x + arm * 0.8f, seat_y, W - 1.6f * arm, 26 * s, 3 * s), paint::scale(col, 0.9f),
          Shade::kMatte);
  it.line({x + W / 2, seat_y + 2}, {x + W / 2, seat_y + 25 * s}, paint::scale(col, 0.65f),
          std::max(1.0f, 0.5f * s));
  for (float ax : {x, x + W - arm})
    it.fill(paint::rect_part(ax, base - 62 * s, arm, 58 * s, 5 * s), paint::scale(col, 0.95f),
            Shade::kCylinder, 0.1f);
  for (float lx : {x + 4 * s, x + W - 7 * s})
    it.fill(paint::rect_part(lx, base - 5 * s, 3 * s, 5 * s), {40, 50, 60}, Shade::kFlat);
  return {Surface{f.id, 0, x + arm + 2, x + W - arm - 2, seat_y, yb, seat_y - top_y + 6 * s}};
}

// The renderer's side of a furniture kind: its finishes, its size range (cm) and its
// painter. The rows follow furniture_kinds(); furniture_specs() checks that they cover it
// and that their finishes are finishes().
using FurniturePainter = std::vector<Surface> (*)(Item&, const Furniture&, const Geometry&, V3 col, Rng&);
struct FurnitureSpec {
  std::string kind;
  std::vector<std::string> finishes;
  float w_lo, w_hi, h_lo, h_hi;
  FurniturePainter paint;
};
const std::vector<FurnitureSpec>& furniture_specs() {
  static const std::vector<FurnitureSpec> v = [] {
    std::vector<FurnitureSpec> specs = {
        {"shelf", {"wooden", "white", "black", "gray"}, 70, 95, 100, 128, paint_shelf},
        {"wagon", {"metal", "white", "black"}, 60, 78, 72, 88, paint_wagon},
        {"table", {"wooden", "white", "black", "gray"}, 85, 120, 68, 76, paint_table},
        {"desk", {"wooden", "white", "black", "gray"}, 95, 125, 72, 78, paint_table},
        {"cabinet", {"wooden", "white", "gray", "black"}, 75, 100, 78, 95, paint_cabinet},
        {"sofa", {"blue", "red", "green", "gray", "brown"}, 130, 165, 80, 90, paint_sofa},
    };
    std::set<std::string> kinds;
    for (const auto& spec : specs) {
      kinds.insert(spec.kind);
      for (const auto& finish : spec.finishes)
        if (index_of(finishes(), finish) < 0)
          throw std::logic_error(std::string("scene generator: finish '").append(finish).append("' of the ") +
                                 spec.kind + " is not in finishes()");
    }
    require_one_row_per_label(kinds, furniture_kinds(), "furniture kind");
    return specs;
  }();
  return v;
}

const FurnitureSpec& furniture_spec(const std::string& kind) {
  for (const auto& spec : furniture_specs())
    if (spec.kind == kind) return spec;
  throw std::invalid_argument("scene generator: no furniture kind '" + kind + "'");
}

std::vector<Surface> draw_furniture(Item& it, const Furniture& f, const Geometry& g, Rng& rng) {
  const V3 col = finish_colour(f.finish, rng);
  paint::shadow(it.c, {g.x + g.w / 2, g.base}, {g.w * 0.55f, std::max(4.0f, 6 * g.s)}, 0.45f);
  return furniture_spec(f.kind).paint(it, f, g, col, rng);
}

// ---------------------------------------------------------------- background
void draw_background(Canvas& c, float floor_y, Rng& rng) {
  static const std::vector<V3> walls = {{200, 215, 225}, {215, 200, 185}, {190, 210, 195}, {210, 210, 212},
                                        {185, 200, 215}, {205, 195, 215}, {170, 190, 200}};
  static const std::vector<V3> floors = {{70, 110, 150}, {110, 125, 135}, {150, 150, 150},
                                         {60, 80, 110},  {120, 105, 95},  {90, 130, 170}};
  const V3 wall = jitter(rng.pick(walls), rng, 0.05f);
  const V3 floor = jitter(rng.pick(floors), rng, 0.08f);
  const int kind = rng.uniform_int(0, 2);  // planks, tiles, carpet
  const int W = c.img.cols, H = c.img.rows;
  for (int y = 0; y < H; ++y) {
    cv::Vec3b* row = c.img.ptr<cv::Vec3b>(y);
    for (int x = 0; x < W; ++x) {
      V3 v;
      if (y < floor_y) {
        const float k = 0.88f + 0.14f * (static_cast<float>(y) / floor_y);
        v = wall * k;
      } else {
        const float t = (y - floor_y) / (H - floor_y);
        v = floor * (0.8f + 0.3f * t);
      }
      for (int ch = 0; ch < 3; ++ch) row[x][ch] = cv::saturate_cast<std::uint8_t>(v[ch]);
    }
  }
  const float vp = W * 0.5f + static_cast<float>(rng.uniform(-80, 80));
  const V3 seam = floor * 0.7f;
  if (kind == 0) {  // planks converging to the vanishing point
    for (int k = -12; k <= 12; ++k) {
      const float xb = vp + k * 70.0f, xt = vp + k * 70.0f * 0.35f;
      cv::line(c.img, cv::Point(cvRound(xt), cvRound(floor_y)), cv::Point(cvRound(xb), H),
               cv::Scalar(seam[0], seam[1], seam[2]), 1, cv::LINE_AA);
    }
  } else if (kind == 1) {  // tiles
    for (int k = -12; k <= 12; ++k) {
      const float xb = vp + k * 90.0f, xt = vp + k * 90.0f * 0.35f;
      cv::line(c.img, cv::Point(cvRound(xt), cvRound(floor_y)), cv::Point(cvRound(xb), H),
               cv::Scalar(seam[0], seam[1], seam[2]), 1, cv::LINE_AA);
    }
    for (float y = floor_y + 12; y < H; y *= 1.0f) {
      cv::line(c.img, cv::Point(0, cvRound(y)), cv::Point(W, cvRound(y)),
               cv::Scalar(seam[0], seam[1], seam[2]), 1, cv::LINE_AA);
      y += 12 + (y - floor_y) * 0.45f;
    }
  }
  // baseboard
  const V3 board = rng.bernoulli(0.5) ? V3{235, 235, 235} : floor * 0.8f;
  cv::rectangle(c.img, cv::Rect(0, cvRound(floor_y) - 8, W, 8), cv::Scalar(board[0], board[1], board[2]),
                cv::FILLED);
  // a window or a picture on the wall, sometimes
  if (rng.bernoulli(0.5)) {
    const int pw = rng.uniform_int(60, 140), ph = rng.uniform_int(50, 100);
    const int px = rng.uniform_int(10, W - pw - 10),
              py = rng.uniform_int(8, std::max(9, cvRound(floor_y * 0.35f)));
    const V3 frame = rng.bernoulli(0.5) ? V3{240, 240, 240} : V3{50, 70, 100};
    cv::rectangle(c.img, cv::Rect(px, py, pw, ph), cv::Scalar(frame[0], frame[1], frame[2]), cv::FILLED);
    const V3 in = rng.bernoulli(0.5) ? V3{230, 200, 150} : jitter(V3{120, 150, 110}, rng, 0.2f);
    cv::rectangle(c.img, cv::Rect(px + 5, py + 5, pw - 10, ph - 10), cv::Scalar(in[0], in[1], in[2]),
                  cv::FILLED);
  }
}

void post_process(cv::Mat3b& img, Rng& rng, double noise_max, float lx) {
  const int W = img.cols, H = img.rows;
  const float bright = static_cast<float>(rng.uniform(0.85, 1.12));
  const V3 tint = {static_cast<float>(rng.uniform(0.94, 1.06)), 1.0f,
                   static_cast<float>(rng.uniform(0.94, 1.06))};
  const float grad = static_cast<float>(rng.uniform(0.05, 0.18)) * (lx < 0 ? -1.0f : 1.0f);
  cv::GaussianBlur(img, img, cv::Size(3, 3), 0.6);
  const double sigma = rng.uniform(1.0, std::max(1.0, noise_max));
  for (int y = 0; y < H; ++y) {
    cv::Vec3b* row = img.ptr<cv::Vec3b>(y);
    const float vy = (y - H * 0.5f) / (H * 0.5f);
    for (int x = 0; x < W; ++x) {
      const float vx = (x - W * 0.5f) / (W * 0.5f);
      const float k = bright * (1 + grad * vx) * (1 - 0.16f * (vx * vx + vy * vy) * 0.5f);
      for (int ch = 0; ch < 3; ++ch) {
        const float v = row[x][ch] * k * tint[ch] + static_cast<float>(sigma * rng.normal());
        row[x][ch] = cv::saturate_cast<std::uint8_t>(v);
      }
    }
  }
}

struct Planned {
  Object obj;
  float cx, by, w, h, depth;
};

// An empty canvas lit from above, from the left or the right.
Canvas lit_canvas(int W, int H, Rng& rng) {
  Canvas c;
  c.img = cv::Mat3b(H, W);
  c.ids = cv::Mat1s::zeros(H, W);
  c.light.lx = static_cast<float>(rng.uniform(-0.7, 0.7));
  c.light.ly = static_cast<float>(rng.uniform(-0.7, -0.3));
  c.light.lz = std::sqrt(std::max(0.1f, 1 - c.light.lx * c.light.lx - c.light.ly * c.light.ly));
  c.light.ambient = static_cast<float>(rng.uniform(0.4, 0.55));
  return c;
}

// 1-3 pieces of furniture, at most one sofa.
std::vector<const FurnitureSpec*> pick_furniture(Rng& rng) {
  const int n = static_cast<int>(rng.weighted({0.3, 0.55, 0.15})) + 1;
  std::vector<const FurnitureSpec*> specs;
  std::vector<double> weights = {0.24, 0.2, 0.2, 0.13, 0.13, 0.1};
  for (int k = 0; k < n; ++k) {
    const auto& spec = furniture_specs()[rng.weighted(weights)];
    if (spec.kind == "sofa") weights[5] = 0;
    specs.push_back(&spec);
  }
  return specs;
}

struct LineUp {
  std::vector<Furniture> furniture;
  std::vector<Geometry> geoms;
};

// Sizes, finishes and places of the pieces along the wall, left to right: one scale (px per
// cm) for the row, each piece a little nearer or farther. Nothing when the row does not fit.
std::optional<LineUp> line_up(const std::vector<const FurnitureSpec*>& specs, int W, int H, float floor_y,
                              float horizon, Rng& rng) {
  std::vector<float> wcm, hcm, gap;
  float total = 0, tallest = 0;
  for (const auto* sp : specs) {
    wcm.push_back(static_cast<float>(rng.uniform(sp->w_lo, sp->w_hi)));
    hcm.push_back(static_cast<float>(rng.uniform(sp->h_lo, sp->h_hi)));
    gap.push_back(static_cast<float>(rng.uniform(8, 35)));
    total += wcm.back() + gap.back();
    tallest = std::max(tallest, hcm.back());
  }
  const float base_floor = std::min(H - 6.0f, floor_y + static_cast<float>(rng.uniform(40, 90)));
  float s = static_cast<float>(rng.uniform(2.4, 3.4));
  s = std::min(s, (W - 30.0f) / total);
  s = std::min(s, (base_floor - 60.0f) / tallest);
  if (s < 1.3f) return std::nullopt;
  float x = (W - total * s) / 2 + gap[0] * s / 2 +
            static_cast<float>(rng.uniform(-1, 1)) * std::max(0.0f, (W - total * s) / 2 - 4);
  LineUp out;
  for (std::size_t k = 0; k < specs.size(); ++k) {
    Furniture f;
    f.id = static_cast<int>(k);
    f.kind = specs[k]->kind;
    f.finish = rng.pick(specs[k]->finishes);
    f.levels = f.kind == "shelf" ? rng.uniform_int(3, 4) : f.kind == "wagon" ? rng.uniform_int(2, 3) : 1;
    const float depth = static_cast<float>(rng.uniform(0.94, 1.05));
    out.geoms.push_back(Geometry{s * depth, x, base_floor + (depth - 1) * 160, wcm[k] * s * depth,
                                 hcm[k] * s * depth, horizon});
    x += (wcm[k] + gap[k]) * s;
    out.furniture.push_back(f);
  }
  return out;
}

// The object kinds of this scene: a few, so that kinds repeat.
std::vector<std::string> scene_palette(Rng& rng) {
  std::vector<std::string> palette = object_kinds();
  rng.shuffle(palette);
  palette.resize(static_cast<std::size_t>(rng.uniform_int(4, 7)));
  return palette;
}

// Twins: the same kind in the same size (and often colour), told apart only by place.
std::string twin_size(const std::string& kind, std::string size, const std::vector<Planned>& planned,
                      const std::vector<Planned>& row, Rng& rng) {
  for (const auto* objects : {&planned, &row})
    for (const auto& p : *objects)
      if (p.obj.kind == kind && rng.bernoulli(0.35)) size = p.obj.size;
  return size;
}

// A colour of the kind, often one an object of the same kind and size already has, so that
// colour alone is not enough.
std::string twin_colour(const std::string& kind, const std::string& size, const std::vector<Planned>& planned,
                        const std::vector<Planned>& row, Rng& rng) {
  std::string colour = rng.pick(colours_of(kind));
  for (const auto* objects : {&planned, &row})
    for (const auto& p : *objects)
      if (p.obj.kind == kind && p.obj.size == size && rng.bernoulli(0.45)) colour = p.obj.colour;
  return colour;
}

// Objects standing left to right on one surface, as many as fit up to min(quota + 1, 5),
// mostly of the palette's kinds. `planned` holds the objects of the surfaces done before.
std::vector<Planned> line_up_objects(const Surface& sf, float s, int quota,
                                     const std::vector<std::string>& palette,
                                     const std::vector<Planned>& planned, int& next_id, Rng& rng) {
  std::vector<Planned> row;
  float cursor = sf.x0 + static_cast<float>(rng.uniform(0, 8 * s));
  for (int tries = 0; tries < 12 && static_cast<int>(row.size()) < std::min(quota + 1, 5); ++tries) {
    std::string kind = rng.bernoulli(0.85) ? rng.pick(palette) : rng.pick(object_kinds());
    const KindSpec ks = kind_specs().at(kind);
    const std::string size = twin_size(kind, rng.bernoulli(0.5) ? "small" : "big", planned, row, rng);
    const float f_size = (size == "small" ? 0.8f : 1.2f) * static_cast<float>(rng.uniform(0.95, 1.05));
    const float ow = kObjectScale * ks.w_cm * s * f_size, oh = kObjectScale * ks.h_cm * s * f_size;
    if (oh > sf.max_h) continue;
    if (cursor + ow > sf.x1) break;
    Object o;
    o.id = next_id;
    o.kind = kind;
    o.colour = twin_colour(kind, size, planned, row, rng);
    o.size = size;
    o.furniture = sf.furniture;
    o.level = sf.level;
    const float depth = static_cast<float>(rng.uniform(0.3, 0.85));
    const float by = sf.y_back + depth * (sf.y_front - sf.y_back) - 1;
    if (by - oh < 2) continue;
    row.push_back(Planned{o, cursor + ow / 2, by, ow, oh, depth});
    ++next_id;
    const float overlap = rng.bernoulli(0.18) ? static_cast<float>(rng.uniform(0.1, 0.3)) * ow : 0;
    cursor += ow + (overlap > 0 ? -overlap : static_cast<float>(rng.uniform(0.15, 1.0)) * ow);
  }
  // sometimes one fewer than fitted; a dropped object leaves a gap in the ids, renumbered later
  if (row.size() > static_cast<std::size_t>(quota) && rng.bernoulli(0.5))
    row.erase(row.begin() + rng.uniform_int(0, static_cast<int>(row.size()) - 1));
  // far to near: the drawing order
  std::stable_sort(row.begin(), row.end(),
                   [](const Planned& a, const Planned& b) { return a.depth < b.depth; });
  return row;
}

// Draws each piece of furniture and plans the objects on its surfaces, about `want` in all,
// shared out by usable width.
std::vector<Planned> furnish(Canvas& c, SceneGraph& graph, const std::vector<Geometry>& geoms,
                             const std::vector<std::string>& palette, int want, Rng& rng) {
  const cv::Rect image(0, 0, c.img.cols, c.img.rows);
  float total_w = 0;
  for (std::size_t k = 0; k < geoms.size(); ++k)
    total_w += geoms[k].w * static_cast<float>(graph.furniture[k].levels);
  std::vector<Planned> planned;
  int next_id = 0;
  for (std::size_t k = 0; k < geoms.size(); ++k) {
    Furniture& f = graph.furniture[k];
    Item item{c, -1, {}};
    const auto surfs = draw_furniture(item, f, geoms[k], rng);
    f.level_y.clear();
    for (const auto& sf : surfs) f.level_y.push_back(sf.y_front);
    const cv::Rect fb = item.bounds & image;
    f.box = Box{static_cast<float>(fb.x), static_cast<float>(fb.y), static_cast<float>(fb.width),
                static_cast<float>(fb.height)};
    for (const auto& sf : surfs) {
      const float avail = sf.x1 - sf.x0;
      const int quota = std::max(1, static_cast<int>(std::round(want * avail / total_w)));
      for (auto& p : line_up_objects(sf, geoms[k].s, quota, palette, planned, next_id, rng))
        planned.push_back(p);
    }
  }
  return planned;
}

// Draws the objects in plan order with their contact shadows and sets their boxes. Returns
// the pixels each one covered when drawn, or nothing when one falls outside the image.
std::optional<std::vector<int>> draw_objects(Canvas& c, std::vector<Planned>& planned, Rng& rng) {
  const cv::Rect image(0, 0, c.img.cols, c.img.rows);
  const float lx = c.light.lx;
  std::vector<int> mask_pixels(planned.size(), 0);
  for (auto& p : planned) {
    const float shadow_w = p.w * 0.55f;
    paint::shadow(c, {p.cx + p.w * 0.1f * (lx < 0 ? 1 : -1), p.by}, {shadow_w, std::max(2.0f, p.h * 0.06f)},
                  0.35f);
    Item item{c, p.obj.id, {}};
    Rng local(rng.next_u64());
    const V3 col = jitter(colour_bgr(p.obj.colour), rng, 0.07f);
    kind_specs().at(p.obj.kind).paint(item, col, stance_at(p.cx, p.by, p.w, p.h), local);
    const cv::Rect b = item.bounds & image;
    if (b.empty()) return std::nullopt;
    p.obj.box = Box{static_cast<float>(b.x), static_cast<float>(b.y), static_cast<float>(b.width),
                    static_cast<float>(b.height)};
    mask_pixels[static_cast<std::size_t>(p.obj.id)] = cv::countNonZero(c.ids(b) == p.obj.id + 1);
  }
  return mask_pixels;
}

// The objects with the share of each hidden by nearer ones, or nothing when one is hidden too
// much to be a fair target.
std::optional<std::vector<Object>> occluded_objects(const Canvas& c, std::vector<Planned>& planned,
                                                    const std::vector<int>& mask_pixels) {
  std::vector<int> visible(planned.size(), 0);
  for (int y = 0; y < c.ids.rows; ++y)
    for (int x = 0; x < c.ids.cols; ++x) {
      const int v = c.ids(y, x);
      if (v > 0) ++visible[static_cast<std::size_t>(v - 1)];
    }
  std::vector<Object> out;
  for (auto& p : planned) {
    const int total_px = std::max(1, mask_pixels[static_cast<std::size_t>(p.obj.id)]);
    const float occ = 1.0f - static_cast<float>(visible[static_cast<std::size_t>(p.obj.id)]) / total_px;
    p.obj.occluded = std::round(std::clamp(occ, 0.0f, 1.0f) * 100) / 100;
    if (p.obj.occluded > 0.6f) return std::nullopt;
    out.push_back(p.obj);
  }
  return out;
}

// Left-to-right order of the objects on each level, by box centre.
void assign_orders(SceneGraph& graph) {
  for (const auto& f : graph.furniture)
    for (int l = 0; l < f.levels; ++l) {
      std::vector<Object*> row;
      for (auto& o : graph.objects)
        if (o.furniture == f.id && o.level == l) row.push_back(&o);
      std::stable_sort(row.begin(), row.end(), [](const Object* a, const Object* b) {
        return a->box.center_x() < b->box.center_x();
      });
      for (std::size_t r = 0; r < row.size(); ++r) row[r]->order = static_cast<int>(r);
    }
}

// One attempt at a scene; nothing when this draw of the dice gives no fair scene.
std::optional<Scene> try_scene(Rng& rng, const SceneConfig& cfg) {
  const int W = cfg.width, H = cfg.height;
  Canvas c = lit_canvas(W, H, rng);
  const float floor_y = H * static_cast<float>(rng.uniform(0.6, 0.72));
  const float horizon = H * static_cast<float>(rng.uniform(0.18, 0.32));
  draw_background(c, floor_y, rng);
  const auto specs = pick_furniture(rng);
  auto row = line_up(specs, W, H, floor_y, horizon, rng);
  if (!row) return std::nullopt;

  Scene scene;
  SceneGraph& graph = scene.graph;
  graph.width = W;
  graph.height = H;
  graph.furniture = std::move(row->furniture);
  const auto palette = scene_palette(rng);
  const int want = rng.uniform_int(cfg.min_objects, cfg.max_objects);
  std::vector<Planned> planned = furnish(c, graph, row->geoms, palette, want, rng);
  if (static_cast<int>(planned.size()) < cfg.min_objects) return std::nullopt;
  if (planned.size() > 30000) return std::nullopt;

  for (std::size_t i = 0; i < planned.size(); ++i) planned[i].obj.id = static_cast<int>(i);
  const auto mask_pixels = draw_objects(c, planned, rng);
  if (!mask_pixels) return std::nullopt;
  auto objects = occluded_objects(c, planned, *mask_pixels);
  if (!objects) return std::nullopt;
  graph.objects = std::move(*objects);
  assign_orders(graph);
  std::sort(graph.objects.begin(), graph.objects.end(),
            [](const Object& a, const Object& b) { return a.id < b.id; });
  post_process(c.img, rng, cfg.noise_sigma_max, c.light.lx);
  scene.image = c.img;
  return scene;
}

}  // namespace

Scene generate_scene(std::uint64_t seed, const SceneConfig& config) {
  if (config.width < 160 || config.height < 120)
    throw std::invalid_argument("generate_scene: image smaller than 160x120");
  for (std::uint64_t attempt = 0; attempt < 64; ++attempt) {
    Rng rng(derive_seed(seed, attempt));
    if (auto s = try_scene(rng, config)) {
      s->graph.validate();
      return std::move(*s);
    }
  }
  throw std::runtime_error("generate_scene: no valid scene in 64 attempts for seed " + std::to_string(seed));
}

cv::Mat draw_annotations(const cv::Mat& bgr, const SceneGraph& graph, int target_id,
                         const std::vector<std::string>& lines, bool all_boxes) {
  const int line_h = 22;
  cv::Mat out(bgr.rows + line_h * static_cast<int>(lines.size()) + (lines.empty() ? 0 : 8), bgr.cols, CV_8UC3,
              cv::Scalar(255, 255, 255));
  bgr.copyTo(out(cv::Rect(0, 0, bgr.cols, bgr.rows)));
  auto rect = [](const Box& b) { return cv::Rect(cvRound(b.x), cvRound(b.y), cvRound(b.w), cvRound(b.h)); };
  if (all_boxes) {
    for (const auto& f : graph.furniture) cv::rectangle(out, rect(f.box), cv::Scalar(160, 160, 160), 1);
    for (const auto& o : graph.objects) cv::rectangle(out, rect(o.box), cv::Scalar(200, 200, 200), 1);
  }
  const Object* t = nullptr;
  for (const auto& o : graph.objects)
    if (o.id == target_id) t = &o;
  if (t) {
    cv::rectangle(out, rect(graph.furniture_of(t->furniture).box), cv::Scalar(255, 80, 0), 3);
    cv::rectangle(out, rect(t->box), cv::Scalar(0, 200, 0), 3);
  }
  for (std::size_t i = 0; i < lines.size(); ++i)
    cv::putText(out, lines[i], cv::Point(6, bgr.rows + 18 + line_h * static_cast<int>(i)),
                cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
  return out;
}

}  // namespace aben::sim
