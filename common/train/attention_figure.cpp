#include "aben/train/attention_figure.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>

namespace aben::train {

namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
const cv::Scalar kBlack(0, 0, 0), kWhite(255, 255, 255), kGreen(40, 200, 40), kBlue(230, 110, 20),
    kRed(30, 30, 220), kGray(110, 110, 110);

cv::Size text_size(const std::string& s, double scale, int thickness = 1) {
  int base = 0;
  return cv::getTextSize(s, kFont, scale, thickness, &base);
}

void text(cv::Mat& img, const std::string& s, cv::Point at, double scale, const cv::Scalar& colour,
          int thickness = 1) {
  cv::putText(img, s, at, kFont, scale, colour, thickness, cv::LINE_AA);
}

// Shortens `s` with "..." until it fits `max_width` pixels.
std::string fit(const std::string& s, int max_width, double scale) {
  if (text_size(s, scale).width <= max_width) return s;
  std::string t = s;
  while (!t.empty() && text_size(t + "...", scale).width > max_width) t.pop_back();
  return t + "...";
}

std::vector<std::string> wrap(const std::string& s, int max_width, double scale) {
  std::vector<std::string> lines;
  std::istringstream in(s);
  std::string word, line;
  while (in >> word) {
    const std::string candidate = line.empty() ? word : line + " " + word;
    if (!line.empty() && text_size(candidate, scale).width > max_width) {
      lines.push_back(line);
      line = word;
    } else {
      line = candidate;
    }
  }
  if (!line.empty()) lines.push_back(line);
  if (lines.empty()) lines.emplace_back();
  return lines;
}

// Scene resized into a (w, h) panel (aspect kept, letterboxed) with the scale and offset used.
struct Fitted {
  cv::Mat image;
  double scale = 1;
  cv::Point offset;
};

Fitted fit_scene(const cv::Mat& scene, int w, int h) {
  Fitted f;
  f.scale = std::min(static_cast<double>(w) / scene.cols, static_cast<double>(h) / scene.rows);
  const int sw = std::max(1, static_cast<int>(std::lround(scene.cols * f.scale)));
  const int sh = std::max(1, static_cast<int>(std::lround(scene.rows * f.scale)));
  f.image = cv::Mat(h, w, CV_8UC3, cv::Scalar(40, 40, 40));
  f.offset = {(w - sw) / 2, (h - sh) / 2};
  cv::Mat resized;
  cv::resize(scene, resized, {sw, sh}, 0, 0, cv::INTER_AREA);
  resized.copyTo(f.image(cv::Rect(f.offset.x, f.offset.y, sw, sh)));
  return f;
}

cv::Rect scaled_box(const Box& b, const Fitted& f) {
  return {f.offset.x + static_cast<int>(std::lround(b.x * f.scale)),
          f.offset.y + static_cast<int>(std::lround(b.y * f.scale)),
          std::max(1, static_cast<int>(std::lround(b.w * f.scale))),
          std::max(1, static_cast<int>(std::lround(b.h * f.scale)))};
}

void caption_bar(cv::Mat& panel, const std::string& s, double scale = 0.5) {
  const int h = text_size("Ag", scale).height + 10;
  cv::Mat bar = panel(cv::Rect(0, 0, panel.cols, std::min(h, panel.rows)));
  cv::Mat dark(bar.size(), bar.type(), cv::Scalar(0, 0, 0));
  cv::addWeighted(bar, 0.35, dark, 0.65, 0, bar);
  text(panel, fit(s, panel.cols - 10, scale), {5, h - 6}, scale, kWhite);
}

cv::Scalar shade(double t) {  // 0 -> white, 1 -> strong blue (BGR)
  t = std::clamp(t, 0.0, 1.0);
  return {255.0, 255.0 - 175.0 * t, 255.0 - 235.0 * t};
}

// Checks that the attention matrices and the chosen steps fit the sentence.
void validate_figure_input(const AttentionFigureInput& in, const AttentionFigureOptions& opt) {
  if (in.scene_bgr.empty() || in.scene_bgr.type() != CV_8UC3)
    throw std::invalid_argument("attention figure: scene_bgr must be a non-empty CV_8UC3 image");
  if (opt.width < 640 || opt.height < 480)
    throw std::invalid_argument("attention figure: size " + std::to_string(opt.width) + "x" +
                                std::to_string(opt.height) + " is too small (at least 640x480)");
  const auto steps = static_cast<Eigen::Index>(in.step_tokens.size());
  if (in.visual_attention.size() > 0) {
    if (in.visual_attention.cols() != steps)
      throw std::invalid_argument("attention figure: visual_attention has " +
                                  std::to_string(in.visual_attention.cols()) + " columns for " +
                                  std::to_string(steps) + " steps");
    if (in.map_h <= 0 || in.map_w <= 0 ||
        in.visual_attention.rows() != static_cast<Eigen::Index>(in.map_h) * in.map_w)
      throw std::invalid_argument("attention figure: visual_attention has " +
                                  std::to_string(in.visual_attention.rows()) + " rows, map is " +
                                  std::to_string(in.map_h) + "x" + std::to_string(in.map_w));
  }
  if (in.linguistic_attention.size() > 0 && in.linguistic_attention.cols() != steps)
    throw std::invalid_argument("attention figure: linguistic_attention has " +
                                std::to_string(in.linguistic_attention.cols()) + " columns for " +
                                std::to_string(steps) + " steps");
  const auto check_steps = [&](const std::vector<int>& s, const char* field) {
    for (int k : s)
      if (k < 0 || k >= steps)
        throw std::invalid_argument(std::string("attention figure: ") + field + " has step " +
                                    std::to_string(k) + ", the sentence has " + std::to_string(steps) +
                                    " steps");
  };
  check_steps(opt.visual_steps, "visual_steps");
  check_steps(opt.linguistic_steps, "linguistic_steps");
}

// Where the parts of the picture go: the title strip, then the scene (left half) beside the
// 2 x 2 VAB panels, then the sentences and the LAB rows below.
struct FigureLayout {
  int width = 0, height = 0;
  int title_h = 30;
  int half = 0;     // width of the scene panel
  int panel_h = 0;  // height of the scene panel (and of two VAB panels)

  FigureLayout(int w, int h)
      : width(w), height(h), half(w / 2), panel_h(std::min(half * 3 / 4, h - title_h - 200)) {}
};

void draw_scene_panel(cv::Mat& img, const AttentionFigureInput& in, const FigureLayout& at) {
  Fitted scene = fit_scene(in.scene_bgr, at.half, at.panel_h);
  cv::rectangle(scene.image, scaled_box(in.source, scene), kBlue, 2, cv::LINE_AA);
  cv::rectangle(scene.image, scaled_box(in.target, scene), kGreen, 2, cv::LINE_AA);
  caption_bar(scene.image, "scene: target (green), source (blue)");
  scene.image.copyTo(img(cv::Rect(0, at.title_h, at.half, at.panel_h)));
}

// Blends the VAB map of step `k`, min-max normalised and coloured, over the fitted scene.
void draw_visual_map(Fitted& small, const AttentionFigureInput& in, int k, double alpha) {
  Eigen::VectorXf m = in.visual_attention.col(k);
  const float lo = m.minCoeff(), hi = m.maxCoeff();
  cv::Mat map(in.map_h, in.map_w, CV_32F);
  for (int y = 0; y < in.map_h; ++y)
    for (int x = 0; x < in.map_w; ++x)
      map.at<float>(y, x) = hi > lo ? (m(y * in.map_w + x) - lo) / (hi - lo) : 0.5f;
  const cv::Rect inner(small.offset.x, small.offset.y, small.image.cols - 2 * small.offset.x,
                       small.image.rows - 2 * small.offset.y);
  cv::Mat up, up8, coloured;
  cv::resize(map, up, inner.size(), 0, 0, cv::INTER_CUBIC);
  up.convertTo(up8, CV_8U, 255.0);
  cv::applyColorMap(up8, coloured, cv::COLORMAP_JET);
  cv::Mat roi = small.image(inner);
  cv::addWeighted(roi, 1.0 - alpha, coloured, alpha, 0, roi);
  cv::rectangle(small.image, scaled_box(in.target, small), kGreen, 1, cv::LINE_AA);
  char range[64];
  std::snprintf(range, sizeof range, "  [%.2f..%.2f]", lo, hi);
  caption_bar(small.image,
              "VAB step " + std::to_string(k + 1) + ": \"" + in.step_tokens[static_cast<std::size_t>(k)] +
                  "\"" + range,
              0.45);
}

void draw_visual_panels(cv::Mat& img, const AttentionFigureInput& in, const AttentionFigureOptions& opt,
                        const FigureLayout& at) {
  const std::vector<int> vsteps = opt.visual_steps.empty()
                                      ? default_visual_steps(static_cast<int>(in.step_tokens.size()))
                                      : opt.visual_steps;
  const int pw = (at.width - at.half) / 2, ph = at.panel_h / 2;
  for (int i = 0; i < 4; ++i) {
    const cv::Rect where(at.half + (i % 2) * pw, at.title_h + (i / 2) * ph, pw, ph);
    Fitted small = fit_scene(in.scene_bgr, pw, ph);
    if (i < static_cast<int>(vsteps.size()) && in.visual_attention.size() > 0)
      draw_visual_map(small, in, vsteps[static_cast<std::size_t>(i)], opt.alpha);
    else
      caption_bar(small.image, in.visual_attention.size() > 0 ? "(no further step)" : "(no visual attention)",
                  0.45);
    small.image.copyTo(img(where));
    cv::rectangle(img, where, kWhite, 1);
  }
}

// The generated sentence (wrapped), up to three references and the note, from baseline `y`.
// Returns the baseline below them.
int draw_sentences(cv::Mat& img, const AttentionFigureInput& in, int y) {
  const int W = img.cols;
  const double ts = 0.55;
  for (const auto& line : wrap("generated: " + in.generated, W - 20, ts)) {
    text(img, line, {10, y}, ts, kRed, 1);
    y += 22;
  }
  for (std::size_t r = 0; r < in.references.size() && r < 3; ++r) {
    text(img, fit("reference " + std::to_string(r + 1) + ": " + in.references[r], W - 20, ts), {10, y}, ts,
         kBlack);
    y += 22;
  }
  if (!in.note.empty()) {
    text(img, fit(in.note, W - 20, 0.5), {10, y}, 0.5, kGray);
    y += 22;
  }
  return y;
}

// Sizes of one LAB row: N context cells, an arrow across `gap`, the predicted subword's frame.
struct LabRowLayout {
  int n = 0;  // context slots
  int pred_w = 150, gap = 30;
  int cell_w = 0, row_h = 0;
};

// One LAB row at top `cy`: the weights of step `k` over its context cells -> the predicted subword.
void draw_linguistic_row(cv::Mat& img, const AttentionFigureInput& in, int k, int cy,
                         const LabRowLayout& row) {
  const Eigen::VectorXf a = in.linguistic_attention.col(k);
  const float lo = a.minCoeff(), hi = a.maxCoeff();
  const int ch = row.row_h - 10;
  for (int s = 0; s < row.n; ++s) {
    const double t = hi > lo ? (a(s) - lo) / (hi - lo) : 0.5;
    const cv::Rect cell(10 + s * row.cell_w, cy, row.cell_w - 4, ch);
    cv::rectangle(img, cell, shade(t), cv::FILLED);
    cv::rectangle(img, cell, cv::Scalar(170, 170, 170), 1);
    const cv::Scalar ink = t > 0.6 ? kWhite : kBlack;
    const std::string label = context_label(in.step_tokens, k, s, row.n);
    text(img, fit(label, cell.width - 6, 0.5), {cell.x + 4, cell.y + ch / 2 - 2}, 0.5, ink);
    char val[16];
    std::snprintf(val, sizeof val, "%.2f", a(s));
    text(img, val, {cell.x + 4, cell.y + ch - 6}, 0.4, ink);
  }
  const int ax = 10 + row.n * row.cell_w;
  cv::arrowedLine(img, {ax, cy + ch / 2}, {ax + row.gap - 6, cy + ch / 2}, kGray, 2, cv::LINE_AA, 0, 0.35);
  const cv::Rect pred(ax + row.gap, cy, row.pred_w - 10, ch);
  cv::rectangle(img, pred, kRed, 2);
  text(img, fit(in.step_tokens[static_cast<std::size_t>(k)], pred.width - 8, 0.55),
       {pred.x + 5, pred.y + ch / 2 + 2}, 0.55, kRed);
  text(img, "step " + std::to_string(k + 1), {pred.x + 5, pred.y + ch - 6}, 0.38, kGray);
}

// The LAB legend line and one row per chosen step, from `y` down to the bottom of the picture.
void draw_linguistic_rows(cv::Mat& img, const AttentionFigureInput& in, const AttentionFigureOptions& opt,
                          int y) {
  const int W = img.cols, H = img.rows;
  LabRowLayout row;
  row.n = static_cast<int>(in.linguistic_attention.rows());
  const std::vector<int> lsteps =
      opt.linguistic_steps.empty() ? default_linguistic_steps(in.linguistic_attention) : opt.linguistic_steps;
  y += 6;
  text(img,
       "LAB: weights a_k over the " + std::to_string(row.n) +
           " preceding subwords (number = a_k, shade relative within the row) -> predicted subword (red)",
       {10, y}, 0.45, kGray);
  y += 10;
  row.cell_w = std::max(20, (W - 20 - row.pred_w - row.gap) / std::max(row.n, 1));
  row.row_h = std::clamp((H - y - 8) / std::max<int>(1, static_cast<int>(lsteps.size())), 30, 70);
  for (int k : lsteps) {
    if (y + row.row_h - 10 > H) break;
    draw_linguistic_row(img, in, k, y, row);
    y += row.row_h;
  }
}

}  // namespace

std::string context_label(const std::vector<std::string>& step_tokens, int step, int slot, int n) {
  const int source_step = step - (n - slot);
  if (source_step < 0) return "[x_f]";
  if (source_step >= static_cast<int>(step_tokens.size())) return "?";
  return step_tokens[static_cast<std::size_t>(source_step)];
}

std::vector<int> default_visual_steps(int steps, int count) {
  std::vector<int> out;
  if (steps <= 0 || count <= 0) return out;
  if (steps <= count) {
    out.resize(static_cast<std::size_t>(steps));
    std::iota(out.begin(), out.end(), 0);
    return out;
  }
  for (int i = 0; i < count; ++i) {
    const int s = static_cast<int>(std::lround(static_cast<double>(i) * (steps - 1) / (count - 1)));
    if (out.empty() || out.back() != s) out.push_back(s);
  }
  return out;
}

std::vector<int> default_linguistic_steps(const Eigen::MatrixXf& a, int count) {
  std::vector<std::pair<double, int>> peaks;
  for (Eigen::Index s = 0; s < a.cols(); ++s) {
    const double contrast = a.col(s).maxCoeff() - a.col(s).mean();
    peaks.emplace_back(-contrast, static_cast<int>(s));
  }
  // Prefer steps with some real context (>= 2 subwords before them) when there are enough.
  std::stable_sort(peaks.begin(), peaks.end(), [](const auto& x, const auto& y) {
    const bool ex = x.second >= 2, ey = y.second >= 2;
    if (ex != ey) return ex;
    return x.first < y.first;
  });
  std::vector<int> out;
  for (const auto& p : peaks) {
    if (static_cast<int>(out.size()) == count) break;
    out.push_back(p.second);
  }
  std::sort(out.begin(), out.end());
  return out;
}

cv::Mat draw_attention_figure(const AttentionFigureInput& in, const AttentionFigureOptions& opt) {
  validate_figure_input(in, opt);
  const FigureLayout at(opt.width, opt.height);
  cv::Mat img(at.height, at.width, CV_8UC3, kWhite);
  text(img, fit(in.title.empty() ? "ABEN attention" : in.title, at.width - 20, 0.6), {10, 21}, 0.6, kBlack);
  draw_scene_panel(img, in, at);
  draw_visual_panels(img, in, opt, at);
  const int y = draw_sentences(img, in, at.title_h + at.panel_h + 26);
  if (in.linguistic_attention.size() > 0) draw_linguistic_rows(img, in, opt, y);
  return img;
}

cv::Mat posterize(const cv::Mat& bgr, int bits) {
  if (bits < 1 || bits > 8)
    throw std::invalid_argument("posterize: bits must be in [1, 8], got " + std::to_string(bits));
  if (bits == 8) return bgr.clone();
  cv::Mat lut(1, 256, CV_8U);
  const int mask = (0xFF << (8 - bits)) & 0xFF, half = 1 << (7 - bits);
  for (int v = 0; v < 256; ++v) lut.at<uchar>(v) = static_cast<uchar>((v & mask) | half);
  cv::Mat out;
  cv::LUT(bgr, lut, out);
  return out;
}

void save_png(const std::filesystem::path& path, const cv::Mat& image) {
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  bool ok = false;
  try {
    ok = cv::imwrite(path.string(), image, {cv::IMWRITE_PNG_COMPRESSION, 9});
  } catch (const cv::Exception& e) {
    throw std::runtime_error(path.string() + ": cannot write PNG: " + e.what());
  }
  if (!ok) throw std::runtime_error(path.string() + ": cannot write PNG");
}

}  // namespace aben::train
