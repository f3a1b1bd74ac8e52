#pragma once
// The paper's Fig. 4: training and validation loss (L_v + L_l + L_g) per epoch, drawn with
// OpenCV: axes with "nice" ticks, labels, a legend, and the best-METEOR epoch marked.
#include <filesystem>
#include <opencv2/core.hpp>
#include <vector>

#include "aben/train/history.hpp"

namespace aben::train {

struct LossPlotOptions {
  int width = 800, height = 500;  // pixels of the whole picture
  bool mark_best_meteor = true;   // a vertical dotted line at the epoch with the best val METEOR,
  int marked_epoch = 0;           // ... or at this epoch (> 0), labelled `marked_label`
  std::string marked_label;
  int self_critical_from = 0;  // > 0: a dashed line where self-critical training starts
  std::string title = "ABEN training and validation loss";
};

// (height, width) CV_8UC3 picture. Works for 0 or 1 records (empty axes / a single marker).
cv::Mat draw_loss_plot(const std::vector<EpochRecord>& records, const LossPlotOptions& options = {});
// Draws and writes a PNG. Throws std::runtime_error naming the path when it cannot be written.
void save_loss_plot(const std::filesystem::path& path, const std::vector<EpochRecord>& records,
                    const LossPlotOptions& options = {});

// Tick positions covering [lo, hi] with about `target` steps of 1, 2 or 5 x 10^k.
std::vector<double> nice_ticks(double lo, double hi, int target = 6);

}  // namespace aben::train
