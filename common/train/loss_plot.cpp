#include "aben/train/loss_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

namespace aben::train {

std::vector<double> nice_ticks(double lo, double hi, int target) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) return {};
  if (hi < lo) std::swap(lo, hi);
  if (hi - lo < 1e-12) {
    lo -= 0.5;
    hi += 0.5;
  }
  const double raw = (hi - lo) / std::max(target, 1);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / mag;
  const double step = (norm < 1.5 ? 1.0 : norm < 3.0 ? 2.0 : norm < 7.0 ? 5.0 : 10.0) * mag;
  std::vector<double> ticks;
  for (double t = std::floor(lo / step) * step; t <= hi + step * 1e-9; t += step) {
    if (t >= lo - step * 1e-9) ticks.push_back(std::abs(t) < step * 1e-9 ? 0.0 : t);
  }
  return ticks;
}

namespace {

std::string format_tick(double v, double step) {
  char buf[32];
  const int decimals = step >= 1 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  std::snprintf(buf, sizeof buf, "%.*f", std::min(decimals, 6), v);
  return buf;
}

void put_text(cv::Mat& img, const std::string& text, cv::Point at, double scale, const cv::Scalar& colour,
              int thickness = 1, bool centre = false, bool right = false) {
  int base = 0;
  const cv::Size size = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, thickness, &base);
  if (centre) at.x -= size.width / 2;
  if (right) at.x -= size.width;
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, thickness, cv::LINE_AA);
}

void dotted_line(cv::Mat& img, cv::Point a, cv::Point b, const cv::Scalar& colour, int dash = 5) {
  const double len = std::hypot(b.x - a.x, b.y - a.y);
  const int n = std::max(1, static_cast<int>(len / dash));
  for (int i = 0; i < n; i += 2) {
    const double t0 = static_cast<double>(i) / n, t1 = std::min(1.0, static_cast<double>(i + 1) / n);
    cv::line(img,
             cv::Point(a.x + static_cast<int>((b.x - a.x) * t0), a.y + static_cast<int>((b.y - a.y) * t0)),
             cv::Point(a.x + static_cast<int>((b.x - a.x) * t1), a.y + static_cast<int>((b.y - a.y) * t1)),
             colour, 1, cv::LINE_AA);
  }
}

const cv::Scalar kBlack(0, 0, 0), kGrid(225, 225, 225), kTrainColour(180, 100, 30), kValColour(20, 120, 240),
    kBestColour(60, 160, 60);

// The plotting area and the data ranges it maps, with their ticks.
struct PlotAxes {
  cv::Rect area;
  double x_lo = 0, x_hi = 1, y_lo = 0, y_hi = 1;
  std::vector<double> xt, yt;

  int px(double x) const {
    return area.x + static_cast<int>(std::lround((x - x_lo) / (x_hi - x_lo) * area.width));
  }
  int py(double y) const {
    return area.y + area.height - static_cast<int>(std::lround((y - y_lo) / (y_hi - y_lo) * area.height));
  }
};

// The y range covers every finite loss (from 0 or a little below the lowest, widened to the
// ticks); the x range covers the epochs (one epoch of room for a single record).
PlotAxes plot_axes(const std::vector<EpochRecord>& records, const LossPlotOptions& options) {
  const int left = 70, right = 20, top = 40, bottom = 55;
  PlotAxes ax;
  ax.area = cv::Rect(left, top, options.width - left - right, options.height - top - bottom);
  double y_lo = INFINITY, y_hi = -INFINITY;
  for (const auto& r : records)
    for (double v : {r.train_total(), r.val_total()})
      if (std::isfinite(v)) {
        y_lo = std::min(y_lo, v);
        y_hi = std::max(y_hi, v);
      }
  if (!std::isfinite(y_lo)) {
    y_lo = 0;
    y_hi = 1;
  }
  y_lo = std::max(0.0, y_lo - 0.05 * (y_hi - y_lo));
  const int max_epoch = records.empty() ? 1 : std::max(1, records.back().epoch);
  const int min_epoch = records.empty() ? 0 : std::min(records.front().epoch, max_epoch);
  ax.x_lo = records.size() <= 1 ? min_epoch - 1 : min_epoch;
  ax.x_hi = std::max<double>(max_epoch, ax.x_lo + 1);
  ax.yt = nice_ticks(y_lo, y_hi, 6);
  if (ax.yt.size() >= 2) {
    y_lo = std::min(y_lo, ax.yt.front());
    y_hi = std::max(y_hi, ax.yt.back());
  }
  ax.y_lo = y_lo;
  ax.y_hi = y_hi;
  ax.xt = nice_ticks(ax.x_lo, ax.x_hi, 8);
  return ax;
}

// Grid lines, ticks and their labels (whole epochs only on x), the frame and the x label.
void draw_grid(cv::Mat& img, const PlotAxes& ax) {
  const cv::Rect& area = ax.area;
  const double ystep = ax.yt.size() >= 2 ? ax.yt[1] - ax.yt[0] : 1.0;
  for (double t : ax.yt) {
    if (t < ax.y_lo - 1e-9 || t > ax.y_hi + 1e-9) continue;
    const int y = ax.py(t);
    cv::line(img, {area.x, y}, {area.x + area.width, y}, kGrid, 1);
    cv::line(img, {area.x - 5, y}, {area.x, y}, kBlack, 1);
    put_text(img, format_tick(t, ystep), {area.x - 8, y + 5}, 0.45, kBlack, 1, false, true);
  }
  for (double t : ax.xt) {
    if (t < ax.x_lo - 1e-9 || t > ax.x_hi + 1e-9 || std::abs(t - std::round(t)) > 1e-9) continue;
    const int x = ax.px(t);
    cv::line(img, {x, area.y}, {x, area.y + area.height}, kGrid, 1);
    cv::line(img, {x, area.y + area.height}, {x, area.y + area.height + 5}, kBlack, 1);
    put_text(img, format_tick(t, 1.0), {x, area.y + area.height + 20}, 0.45, kBlack, 1, true);
  }
  cv::rectangle(img, area, kBlack, 1);
  put_text(img, "epoch", {area.x + area.width / 2, img.rows - 12}, 0.55, kBlack, 1, true);
}

// OpenCV draws no vertical text: the label is drawn on a small canvas and rotated.
void draw_y_label(cv::Mat& img, const cv::Rect& area) {
  const std::string label = "loss (L_v + L_l + L_g)";
  int base = 0;
  const cv::Size s = cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, 0.55, 1, &base);
  cv::Mat canvas(s.height + base + 4, s.width + 4, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(canvas, label, {2, s.height + 1}, cv::FONT_HERSHEY_SIMPLEX, 0.55, kBlack, 1, cv::LINE_AA);
  cv::Mat rotated;
  cv::rotate(canvas, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
  const int x0 = 4, y0 = area.y + area.height / 2 - rotated.rows / 2;
  if (y0 >= 0 && y0 + rotated.rows <= img.rows && x0 + rotated.cols <= img.cols)
    rotated.copyTo(img(cv::Rect(x0, y0, rotated.cols, rotated.rows)));
}

void draw_self_critical_marker(cv::Mat& img, const PlotAxes& ax, int epoch) {
  const int x = ax.px(epoch);
  const cv::Scalar sc_colour(120, 120, 120);
  dotted_line(img, {x, ax.area.y}, {x, ax.area.y + ax.area.height}, sc_colour);
  put_text(img, "self-critical ->", {x - 4, ax.area.y + 16}, 0.42, sc_colour, 1, false,
           true);  // left of the line: the legend sits top right
}

// The epoch with the best val METEOR, or options.marked_epoch: a dotted line and its METEOR.
void draw_best_marker(cv::Mat& img, const PlotAxes& ax, const std::vector<EpochRecord>& records,
                      const LossPlotOptions& options) {
  auto best = std::max_element(records.begin(), records.end(),
                               [](const auto& a, const auto& b) { return a.val_meteor < b.val_meteor; });
  std::string label = "best val METEOR";
  if (options.marked_epoch > 0) {
    best = std::find_if(records.begin(), records.end(),
                        [&](const auto& r) { return r.epoch == options.marked_epoch; });
    label =
        options.marked_label.empty() ? "epoch " + std::to_string(options.marked_epoch) : options.marked_label;
  }
  if (best == records.end() || (!(best->val_meteor > 0) && options.marked_epoch <= 0)) return;
  const cv::Rect& area = ax.area;
  const int x = ax.px(best->epoch);
  dotted_line(img, {x, area.y}, {x, area.y + area.height}, kBestColour);
  char buf[96];
  std::snprintf(buf, sizeof buf, "%s, METEOR %.3f", label.c_str(), best->val_meteor);
  const bool room_right = x + 300 < area.x + area.width;
  put_text(img, buf, {room_right ? x + 4 : x - 4, area.y + area.height - 8}, 0.42, kBestColour, 1, false,
           !room_right);
}

// A polyline through the finite values, with dots while there are few epochs.
template <typename Value>
void draw_curve(cv::Mat& img, const PlotAxes& ax, const std::vector<EpochRecord>& records, Value value,
                const cv::Scalar& colour) {
  std::vector<cv::Point> pts;
  for (const auto& r : records)
    if (std::isfinite(value(r))) pts.emplace_back(ax.px(r.epoch), ax.py(value(r)));
  if (pts.size() >= 2) cv::polylines(img, pts, false, colour, 2, cv::LINE_AA);
  for (const auto& p : pts)
    if (pts.size() < 40) cv::circle(img, p, 3, colour, cv::FILLED, cv::LINE_AA);
}

// Top right inside the axes.
void draw_legend(cv::Mat& img, const cv::Rect& area) {
  const int lw = 150, lh = 50, lx = area.x + area.width - lw - 10, ly = area.y + 10;
  cv::rectangle(img, cv::Rect(lx, ly, lw, lh), cv::Scalar(255, 255, 255), cv::FILLED);
  cv::rectangle(img, cv::Rect(lx, ly, lw, lh), cv::Scalar(150, 150, 150), 1);
  cv::line(img, {lx + 10, ly + 16}, {lx + 40, ly + 16}, kTrainColour, 2, cv::LINE_AA);
  put_text(img, "training", {lx + 48, ly + 21}, 0.48, kBlack);
  cv::line(img, {lx + 10, ly + 36}, {lx + 40, ly + 36}, kValColour, 2, cv::LINE_AA);
  put_text(img, "validation", {lx + 48, ly + 41}, 0.48, kBlack);
}

}  // namespace

cv::Mat draw_loss_plot(const std::vector<EpochRecord>& records, const LossPlotOptions& options) {
  if (options.width < 200 || options.height < 150)
    throw std::invalid_argument("draw_loss_plot: picture " + std::to_string(options.width) + "x" +
                                std::to_string(options.height) + " is too small (at least 200x150)");
  cv::Mat img(options.height, options.width, CV_8UC3, cv::Scalar(255, 255, 255));
  const PlotAxes ax = plot_axes(records, options);
  draw_grid(img, ax);
  draw_y_label(img, ax.area);
  put_text(img, options.title, {options.width / 2, 26}, 0.6, kBlack, 1, true);
  if (options.self_critical_from > 0 && !records.empty() &&
      options.self_critical_from <= records.back().epoch)
    draw_self_critical_marker(img, ax, options.self_critical_from);
  if (options.mark_best_meteor && !records.empty()) draw_best_marker(img, ax, records, options);
  draw_curve(
      img, ax, records, [](const EpochRecord& r) { return r.train_total(); }, kTrainColour);
  draw_curve(
      img, ax, records, [](const EpochRecord& r) { return r.val_total(); }, kValColour);
  draw_legend(img, ax.area);
  return img;
}

void save_loss_plot(const std::filesystem::path& path, const std::vector<EpochRecord>& records,
                    const LossPlotOptions& options) {
  const cv::Mat img = draw_loss_plot(records, options);
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  bool ok = false;
  try {
    ok = cv::imwrite(path.string(), img);
  } catch (const cv::Exception& e) {
    throw std::runtime_error("loss plot " + path.string() + ": cannot be written: " + e.what());
  }
  if (!ok) throw std::runtime_error("loss plot " + path.string() + ": cannot be written");
}

}  // namespace aben::train
