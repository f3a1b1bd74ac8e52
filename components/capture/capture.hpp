#pragma once
// aben-capture: publishes fetch queries (aben/fetch_query) bracketed by RunControl
// RUN_START / RUN_END{query_count} (aben/run_control).
//
// Sources (CaptureSource): a data-set split (with references and the scene-graph JSON, for
// evaluation), a folder of images with a box file, a video file or camera (OpenCV
// VideoCapture) with fixed boxes, or one image with boxes from the command line.
// Pacing: --rate HZ, or as fast as the pipeline answers: at most --window queries are
// published and not yet answered by an Instruction (component::InFlightWindow), which bounds
// every reader's and worker's memory; a query nobody answers frees its slot after
// --answer-timeout.
//
// Two layers: make_query() is the pure step (item -> validated FetchQuery, no DDS) and
// run_capture() the DDS loop.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "aben/msg/fetch_query.hpp"
#include "aben/util/box.hpp"
#include "component/options.hpp"
#include "component/wait_for.hpp"

namespace aben::capture {

// One query before it gets its id and time stamp. The image is BGR (as OpenCV reads it).
struct CaptureItem {
  std::string sample_id;
  cv::Mat image_bgr;
  Box target, source;
  std::vector<std::string> references;
  std::string scene_graph_json;
  std::string image_error;  // why the image could not be read (the item is then rejected)
};

class CaptureSource {
 public:
  virtual ~CaptureSource() = default;
  // The next item, or nullopt at the end. Throws std::runtime_error naming the file on an
  // unreadable input that should stop the run (setup errors); a bad single item (an
  // unreadable image) is returned as is and rejected by make_query, and the run goes on.
  virtual std::optional<CaptureItem> next() = 0;
  // Number of items when known, -1 otherwise (live camera).
  virtual std::int64_t size() const = 0;
  virtual std::string describe() const = 0;
};

// Samples of `split` of the data set in `dir`, from `offset`, at most `limit` (0 = all).
std::unique_ptr<CaptureSource> make_dataset_source(const std::filesystem::path& dir, const std::string& split,
                                                   std::size_t limit = 0, std::size_t offset = 0);
// Images of `dir` listed in `box_file` (JSON Lines, one object per query):
//   {"image": "kitchen.png", "target": [x, y, w, h], "source": [x, y, w, h],
//    "id": "optional sample id", "references": ["optional", ...]}
std::unique_ptr<CaptureSource> make_folder_source(const std::filesystem::path& dir,
                                                  const std::filesystem::path& box_file);
// Frames of a video file, or of camera `device` ("0", "/dev/video0"), every `every`-th frame,
// at most `limit` (0 = until the stream ends), each with the same boxes.
std::unique_ptr<CaptureSource> make_video_source(const std::string& path_or_device, const Box& target,
                                                 const Box& source, std::size_t limit = 0, int every = 1);
// One image file with the given boxes, `repeat` times.
std::unique_ptr<CaptureSource> make_image_source(const std::filesystem::path& image, const Box& target,
                                                 const Box& source, std::size_t repeat = 1);

// The input the command line names: exactly one of dataset, folder, video, camera, image.
struct SourceChoice {
  std::string dataset, split = "test";  // --dataset DIR --split S
  std::string folder, boxes;            // --folder DIR --boxes FILE
  std::string video, camera, image;     // with target and source "x,y,w,h"
  std::string target, source;
  std::size_t limit = 0, offset = 0, repeat = 1;
  int every = 1;
};
// The source of the choice. Throws std::invalid_argument when no input or a needed box is missing.
std::unique_ptr<CaptureSource> open_source(const SourceChoice& choice);

struct QueryLimits {
  int max_side = 8192;  // an image side above this is rejected as oversized
};

// The pure step: item -> FetchQuery of run `run_id` (request id "<run_id>/<seq>", rgb8,
// capture_time_ns = time_ns). Throws std::invalid_argument naming the field on an empty or
// oversized image or a box outside the image.
msg::FetchQuery make_query(const CaptureItem& item, const std::string& run_id, std::uint64_t seq,
                           std::int64_t time_ns, const QueryLimits& limits = {});

// Parses "x,y,w,h" (the command-line box form). Throws std::invalid_argument naming `field`.
Box parse_box(const std::string& text, const std::string& field);

// Heartbeats of these kinds (e.g. {"encoder", 2}) the capture waits for before RUN_START.
using component::parse_wait_for;
using component::WaitFor;

// Raw malformed samples the capture can inject after the first query (fault tests): "image"
// (byte length not width*height*3), "box" (target leaves the image), "features" (an
// EncodedFeatures whose target feature has the wrong size).
enum class Fault { kCorruptImage, kBoxOutside, kWrongSizeFeatures };
std::vector<Fault> parse_faults(const std::string& text);

struct CaptureConfig {
  component::CommonOptions common;
  std::string run_id;  // empty: "run-<unix seconds>-<pid>"
  double rate_hz = 0;  // 0: as fast as the readers take them
  std::vector<WaitFor> wait_for;
  int wait_readers = 0;  // matched readers on aben/fetch_query before starting
  double wait_timeout_s = 60;
  std::size_t window = 32;       // queries published and not yet answered (0: unlimited)
  double answer_timeout_s = 60;  // an unanswered query frees its window slot after this long
  std::vector<Fault> faults;
  QueryLimits limits;
  bool progress = true;
  bool handle_signals = true;
};

struct CaptureSummary {
  std::string run_id;
  std::uint64_t published = 0;
  std::uint64_t rejected = 0;
  std::uint64_t faults_injected = 0;
  std::uint64_t unanswered = 0;  // window slots freed by --answer-timeout, not by an answer
  bool interrupted = false;
  bool acked = false;
  double seconds = 0;
};

// The DDS loop. Throws on setup errors (no readers in time, DDS failures).
CaptureSummary run_capture(CaptureSource& source, const CaptureConfig& config);

}  // namespace aben::capture
