// aben-capture: publishes fetch queries from a data set split, a folder of images with a
// box file, a video file or camera, or one image (see capture.hpp, docs/components.md).
#include <CLI/CLI.hpp>
#include <iostream>

#include "aben/util/cli_checks.hpp"
#include "aben/util/log.hpp"
#include "capture/capture.hpp"
#include "component/options.hpp"

int main(int argc, char** argv) {
  using namespace aben::capture;
  CaptureConfig cfg;
  SourceChoice in;
  std::string wait_for, faults;
  bool no_progress = false;
  CLI::App app{
      "aben-capture: publishes fetch queries (aben/fetch_query) and the run markers (aben/run_control)"};
  aben::component::add_common_options(app, cfg.common);
  auto* o_ds = app.add_option("--dataset", in.dataset, "Data set folder (annotations.json): publish a split");
  app.add_option("--split", in.split, "Split of --dataset: train, val or test")->capture_default_str();
  auto* o_folder = app.add_option("--folder", in.folder, "Folder of images; --boxes lists the queries");
  app.add_option("--boxes", in.boxes, "JSON Lines box file for --folder ({\"image\",\"target\",\"source\"})");
  auto* o_video =
      app.add_option("--video", in.video, "Video file (OpenCV VideoCapture); boxes from --target/--source");
  auto* o_cam = app.add_option("--camera", in.camera, "Camera index or device (e.g. 0, /dev/video0)");
  auto* o_image = app.add_option("--image", in.image, "One image file; boxes from --target/--source");
  app.add_option("--target", in.target, "Target box x,y,w,h in pixels (--video, --camera, --image)");
  app.add_option("--source", in.source, "Source box x,y,w,h in pixels (--video, --camera, --image)");
  app.add_option("--limit", in.limit, "Publish at most N queries (0: all)")
      ->check(aben::util::finite_in(0))
      ->capture_default_str();
  app.add_option("--offset", in.offset, "Skip the first N samples of the split")
      ->check(aben::util::finite_in(0))
      ->capture_default_str();
  app.add_option("--repeat", in.repeat, "Publish --image N times")
      ->check(aben::util::finite_in(1))
      ->capture_default_str();
  app.add_option("--every", in.every, "Use every N-th video frame")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--rate", cfg.rate_hz, "Queries per second (0: as fast as the readers take them)")
      ->check(aben::util::finite_in(0, 1e6))
      ->capture_default_str();
  app.add_option("--window", cfg.window,
                 "Flow control: at most N queries published and not yet answered (0: unlimited)")
      ->check(aben::util::finite_in(0, 1000000))
      ->capture_default_str();
  app.add_option("--answer-timeout", cfg.answer_timeout_s,
                 "Seconds after which an unanswered query frees its --window slot")
      ->check(aben::util::finite_in(0.1, 86400))
      ->capture_default_str();
  app.add_option("--run-id", cfg.run_id, "Run id (default: run-<unix time>-<pid>)");
  app.add_option("--wait-for", wait_for,
                 "Wait for running heartbeats first, e.g. encoder=2,decoder=2,metrics");
  app.add_option("--wait-readers", cfg.wait_readers, "Wait for N matched readers on aben/fetch_query")
      ->check(aben::util::finite_in(0, 1000))
      ->capture_default_str();
  app.add_option("--wait-timeout", cfg.wait_timeout_s, "Seconds to wait for components/readers/acks")
      ->check(aben::util::finite_in(0, 86400))
      ->capture_default_str();
  app.add_option("--max-side", cfg.limits.max_side, "Reject images with a side above N pixels")
      ->check(aben::util::finite_in(1, 1 << 16))
      ->capture_default_str();
  app.add_option("--inject-faults", faults,
                 "Test: after the first query send malformed samples: image,box,features");
  app.add_flag("--no-progress", no_progress, "No progress bar");
  o_ds->excludes(o_folder)->excludes(o_video)->excludes(o_cam)->excludes(o_image);
  o_folder->excludes(o_video)->excludes(o_cam)->excludes(o_image);
  o_video->excludes(o_cam)->excludes(o_image);
  o_cam->excludes(o_image);
  CLI11_PARSE(app, argc, argv);
  return aben::component::run_main("aben-capture", [&] {
    aben::component::apply_common_options(cfg.common, "capture");
    cfg.progress = !no_progress;
    cfg.wait_for = parse_wait_for(wait_for);
    cfg.faults = parse_faults(faults);
    const std::unique_ptr<CaptureSource> src = open_source(in);
    const CaptureSummary s = run_capture(*src, cfg);
    std::cout << "run_id=" << s.run_id << " published=" << s.published << " rejected=" << s.rejected
              << " faults=" << s.faults_injected << " unanswered=" << s.unanswered
              << " acked=" << (s.acked ? 1 : 0) << " interrupted=" << (s.interrupted ? 1 : 0)
              << " seconds=" << s.seconds << std::endl;
    return s.interrupted ? 130 : 0;
  });
}
