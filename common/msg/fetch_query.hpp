#pragma once
// A fetch query: the scene image plus the target and source boxes the instruction must
// describe. Published by aben-capture; read by aben-encoder and aben-metrics.
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "aben/util/box.hpp"

namespace aben::msg {

// Channel order of an 8-bit 3-channel image. OpenCV's own functions (imread, imshow,
// cvtColor defaults) assume BGR; the DDS traffic of aben is RGB (kRgb8) by default.
enum class PixelEncoding { kRgb8, kBgr8 };
std::string_view to_string(PixelEncoding e);                // "rgb8" / "bgr8"
PixelEncoding parse_pixel_encoding(std::string_view name);  // throws std::invalid_argument

struct FetchQuery {
  std::string request_id;  // unique key, e.g. "<run_id>/<seq>"
  std::string run_id;
  std::uint64_t seq = 0;  // 0-based position within the run
  std::string sample_id;  // data-set sample name
  cv::Mat image;          // (height, width) CV_8UC3, channel order given by `encoding`
  PixelEncoding encoding = PixelEncoding::kRgb8;
  Box target;  // pixels, top-left origin, inside the image
  Box source;
  std::vector<std::string> references;  // empty when not evaluating
  std::string scene_graph_json;         // opaque JSON, empty when absent
  std::int64_t capture_time_ns = 0;
};

// Throws std::invalid_argument naming the field ("FetchQuery.target: ...") when the
// request id is empty, the image is empty or not CV_8UC3, or a box is non-finite,
// non-positive or outside the image.
void validate(const FetchQuery& q);

}  // namespace aben::msg
