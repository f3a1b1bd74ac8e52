#pragma once
// aben-demo-pub / aben-demo-sub: fetch queries with real 640x480 rgb8 images over DDS,
// verified end to end. The transport check of aben until the real pipeline runs, and the
// processes of the DDS integration tests.
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "aben/msg/fetch_query.hpp"

namespace aben::demo {

// A recognisable synthetic scene, different per `seq` and deterministic: a coloured
// gradient room, a wagon (the source box), an object on it (the target box) and the
// sample number written on the wall. CV_8UC3 in RGB order.
cv::Mat synthesize_scene(std::uint64_t seq, int width, int height, Box* target = nullptr,
                         Box* source = nullptr);

// The demo query `seq` of run `run_id` (request id "<run_id>/<seq>", rgb8 image).
msg::FetchQuery make_demo_query(const std::string& run_id, std::uint64_t seq, int width, int height);

// FNV-1a 64 over the pixel bytes, row by row (views and copies of one image agree).
std::uint64_t image_checksum(const cv::Mat& image);

// Malformed raw samples the publisher can inject (each followed by good samples).
enum class Malformed { kByteLength, kBoxOutside, kNaNBox };
Malformed parse_malformed(const std::string& name);  // "length", "box", "nan"

struct PublisherConfig {
  int domain = -1;  // -1: DDS_DOMAIN_DEFAULT
  std::string partition;
  std::string run_id = "demo";
  std::uint64_t count = 100;
  double rate_hz = 0;  // 0: as fast as the readers take them
  int width = 640;
  int height = 480;
  std::uint32_t wait_readers = 1;
  double wait_seconds = 10;
  std::vector<Malformed> malformed;  // injected after the first good sample
  bool progress = true;
  bool unregister = false;     // unregister each query's instance after writing it
  bool handle_signals = true;  // SIGINT / SIGTERM stop the run cleanly
};

struct PublisherSummary {
  std::uint64_t sent = 0;
  std::uint64_t malformed_sent = 0;
  std::uint64_t bytes = 0;
  double seconds = 0;
  std::uint32_t readers = 0;  // most readers matched during the run
  bool acked = false;
  bool interrupted = false;
};

// Waits for `wait_readers` readers, publishes RUN_START, `count` queries, RUN_END, then
// waits for the acknowledgements. Stops early on SIGINT / SIGTERM.
PublisherSummary run_publisher(const PublisherConfig& config);

struct SubscriberConfig {
  int domain = -1;
  std::string partition;
  std::uint64_t count = 0;  // stop after this many good samples (0: on RUN_END / idle)
  double idle_seconds = 0;  // stop after this long without traffic (0: never)
  bool verify = true;       // regenerate each image and compare checksums
  // Reader resource limit (samples held before the writer is throttled); <= 0: unlimited, the
  // default (a full reader can stall a reliable writer in Cyclone 0.10).
  int max_samples = 0;
  bool handle_signals = true;  // SIGINT / SIGTERM stop the run cleanly
};

struct SubscriberSummary {
  std::uint64_t received = 0;          // good samples
  std::uint64_t in_order = 0;          // received with seq == previous + 1 (first: 0)
  std::uint64_t corrupt = 0;           // checksum differs from the regenerated image
  std::uint64_t rejected = 0;          // malformed samples (logged, dropped)
  std::uint64_t bytes = 0;             // image bytes of the good samples
  std::uint64_t end_of_run_count = 0;  // query_count of RUN_END, 0 when not seen
  bool end_of_run = false;
  bool interrupted = false;    // stopped by SIGINT / SIGTERM
  double seconds = 0;          // first to last good sample
  std::uint64_t expected = 0;  // config count, else RUN_END's count, else 0
  // Everything expected arrived, in order and intact.
  bool ok() const { return corrupt == 0 && in_order == received && received >= expected; }
};

// Receives fetch queries until `count` good ones, RUN_END with everything received, the
// idle timeout, or a shutdown signal. Malformed samples are logged (naming the field),
// counted and dropped.
SubscriberSummary run_subscriber(const SubscriberConfig& config);

// One line, key=value, for scripts and tests: "received=1000 in_order=1000 ...".
std::string format_summary(const SubscriberSummary& s);
std::string format_summary(const PublisherSummary& s);

}  // namespace aben::demo
