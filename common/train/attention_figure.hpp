#pragma once
// The attention picture of one decoded sample (the paper's Figs. 5-6, aben-viz):
//   * top left: the scene with the target (green) and source (blue) boxes;
//   * top right: the visual attention branch's map at four chosen steps, upsampled to the scene,
//     coloured (JET) and blended over it, each titled with the subword emitted at that step;
//   * middle: the generated sentence and the reference sentences;
//   * bottom: for three chosen steps, the linguistic attention branch's weights over the N
//     preceding subwords (white -> blue, the value under each), the predicted subword in a red
//     frame, as in Fig. 6.
// Inputs are plain matrices so the drawing does not depend on how they were produced.
#include <Eigen/Core>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "aben/util/box.hpp"

namespace aben::train {

struct AttentionFigureInput {
  cv::Mat scene_bgr;                     // CV_8UC3, any size
  Box target, source;                    // in scene pixels
  std::vector<std::string> step_tokens;  // subword emitted at each step (the last may be "[SEP]")
  std::string generated;                 // the generated sentence as text
  std::vector<std::string> references;
  Eigen::MatrixXf visual_attention;  // (map_h*map_w, steps): VAB map per step (column y*map_w + x)
  int map_h = 0, map_w = 0;
  Eigen::MatrixXf linguistic_attention;  // (N, steps): LAB weights per step, row N-1 = the most recent
  std::string title;                     // e.g. the sample id
  std::string note;                      // one gray line under the references (e.g. the referential check)
};

struct AttentionFigureOptions {
  int width = 1280, height = 900;  // the whole picture; content is laid out inside it
  double alpha = 0.5;              // opacity of the coloured map over the scene
  std::vector<int> visual_steps;   // 0-based steps for the four VAB panels; empty: spread over the sentence
  std::vector<int> linguistic_steps;  // steps for the LAB rows; empty: the three most peaked
};

// The label of context slot `slot` (0..N-1) at step `step`: the subword emitted `N - slot` steps
// earlier, or "[x_f]" (the encoder feature that fills the context before the sentence starts).
std::string context_label(const std::vector<std::string>& step_tokens, int step, int slot, int n);

// The steps drawn by default (see AttentionFigureOptions).
std::vector<int> default_visual_steps(int steps, int count = 4);
std::vector<int> default_linguistic_steps(const Eigen::MatrixXf& linguistic_attention, int count = 3);

// Throws std::invalid_argument naming the field when the inputs disagree (attention columns vs
// steps, map size vs rows, a step out of range, an empty scene).
cv::Mat draw_attention_figure(const AttentionFigureInput& input, const AttentionFigureOptions& options = {});
void save_png(const std::filesystem::path& path, const cv::Mat& image);  // throws naming the path
// Keeps the top `bits` bits of every channel (bin centres): a picture of a noisy scene compresses
// about 5x better as PNG (for docs). Throws std::invalid_argument unless 1 <= bits <= 8.
cv::Mat posterize(const cv::Mat& bgr, int bits);

}  // namespace aben::train
