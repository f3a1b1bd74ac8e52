#include "capture/capture.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "aben/data/dataset.hpp"
#include "aben/sim/scene_graph.hpp"
#include "fixtures.hpp"
#include "support/error_message.hpp"

namespace aben::capture {
namespace {

CaptureItem item_of(int w, int h) {
  CaptureItem it;
  it.sample_id = "s";
  it.image_bgr = cv::Mat(h, w, CV_8UC3, cv::Scalar(10, 20, 30));  // B, G, R
  it.target = {2, 2, 4, 4};
  it.source = {0, 0, static_cast<float>(w), static_cast<float>(h)};
  it.references = {"the cup"};
  return it;
}

TEST(MakeQuery, BuildsAnRgbQueryWithIdAndTime) {
  const auto q = make_query(item_of(16, 12), "run", 7, 1234);
  EXPECT_EQ(q.request_id, "run/7");
  EXPECT_EQ(q.run_id, "run");
  EXPECT_EQ(q.seq, 7u);
  EXPECT_EQ(q.capture_time_ns, 1234);
  EXPECT_EQ(q.encoding, msg::PixelEncoding::kRgb8);
  const auto px = q.image.at<cv::Vec3b>(3, 3);
  EXPECT_EQ(px[0], 30);  // red first
  EXPECT_EQ(px[2], 10);
  EXPECT_EQ(q.references, std::vector<std::string>{"the cup"});
}

TEST(MakeQuery, RejectsBadItemsNamingTheField) {
  auto outside = item_of(16, 12);
  outside.target = {14, 2, 8, 4};
  EXPECT_THROW(
      {
        try {
          make_query(outside, "run", 0, 0);
        } catch (const std::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("FetchQuery.target"), std::string::npos) << e.what();
          throw;
        }
      },
      std::invalid_argument);
  CaptureItem empty = item_of(16, 12);
  empty.image_bgr = cv::Mat();
  EXPECT_THROW(make_query(empty, "run", 0, 0), std::invalid_argument);
  QueryLimits small;
  small.max_side = 8;
  EXPECT_THROW(make_query(item_of(16, 12), "run", 0, 0, small), std::invalid_argument);
}

TEST(CaptureParsing, BoxesWaitForAndFaults) {
  EXPECT_EQ(parse_box("1,2.5,3,4", "--target"), (Box{1, 2.5f, 3, 4}));
  EXPECT_THROW(parse_box("1,2,3", "--target"), std::invalid_argument);
  EXPECT_THROW(parse_box("1,2,3,4,5", "--target"), std::invalid_argument);
  const auto w = parse_wait_for("encoder=2,decoder,metrics=1");
  ASSERT_EQ(w.size(), 3u);
  EXPECT_EQ(w[0].kind, "encoder");
  EXPECT_EQ(w[0].count, 2);
  EXPECT_EQ(w[1].count, 1);
  EXPECT_THROW(parse_wait_for("robot=1"), std::invalid_argument);
  EXPECT_THROW(parse_wait_for("encoder=0"), std::invalid_argument);
  EXPECT_EQ(parse_faults("image,box,features").size(), 3u);
  EXPECT_THROW(parse_faults("nan"), std::invalid_argument);
}

TEST(DatasetSource, PublishesTheSplitWithReferencesAndSceneGraphs) {
  const auto& dir = testing::tiny_dataset();
  const auto ds = data::load_dataset(dir);
  const auto expected = ds.samples(data::Split::kTrain);
  auto src = make_dataset_source(dir, "train");
  ASSERT_EQ(src->size(), static_cast<std::int64_t>(expected.size()));
  std::size_t n = 0;
  while (auto item = src->next()) {
    const auto& s = *expected[n];
    EXPECT_EQ(item->sample_id, s.id);
    EXPECT_EQ(item->target, s.target_box);
    EXPECT_EQ(item->references, s.references);
    ASSERT_FALSE(item->scene_graph_json.empty());
    const auto g = nlohmann::json::parse(item->scene_graph_json).get<sim::SceneGraph>();
    EXPECT_EQ(g, *ds.image_of(s).scene);
    EXPECT_EQ(cv::norm(item->image_bgr, ds.load_image(s), cv::NORM_INF), 0.0);
    ++n;
  }
  EXPECT_EQ(n, expected.size());
  auto limited = make_dataset_source(dir, "train", 3, 2);
  EXPECT_EQ(limited->size(), 3);
  EXPECT_EQ(limited->next()->sample_id, expected[2]->id);
  EXPECT_THROW(make_dataset_source(dir, "holdout"), std::invalid_argument);
}

TEST(DatasetSource, AnUndecodableImageIsRejectedAndTheRunGoesOn) {
  const auto dir = testing::temp_dir("capture-bad-png");
  std::filesystem::remove_all(dir);
  std::filesystem::copy(testing::tiny_dataset(), dir, std::filesystem::copy_options::recursive);
  const auto ds = data::load_dataset(dir);
  const auto samples = ds.samples(data::Split::kTrain);
  ASSERT_GE(samples.size(), 3u);
  const auto bad_path = ds.image_of(*samples[1]).path;
  std::ofstream(bad_path, std::ios::binary | std::ios::trunc) << "\x89PNG not really";
  auto src = make_dataset_source(dir, "train");
  std::size_t good = 0, bad = 0;
  while (auto item = src->next()) {
    const bool shares_bad_image = ds.image_of(*samples[good + bad]).path == bad_path;
    if (shares_bad_image) {
      ++bad;
      EXPECT_NE(test::error_message<std::invalid_argument>([&] {
                  make_query(*item, "run", 0, 0);
                }).find(bad_path.string()),
                std::string::npos);  // the message names the file
    } else {
      ++good;
      EXPECT_NO_THROW(make_query(*item, "run", 0, 0));
    }
  }
  EXPECT_GE(bad, 1u);
  EXPECT_EQ(good + bad, samples.size());  // every sample after the bad one still came
}

TEST(FolderSource, ReadsTheBoxFileAndNamesBadLines) {
  const auto dir = testing::temp_dir("capture-folder");
  cv::imwrite((dir / "a.png").string(), cv::Mat(20, 30, CV_8UC3, cv::Scalar(1, 2, 3)));
  {
    std::ofstream f(dir / "boxes.jsonl");
    f << R"({"image": "a.png", "target": [1, 1, 5, 5], "source": [0, 0, 30, 20], "references": ["x"]})"
      << "\n\n";
    f << R"({"image": "missing.png", "target": [1, 1, 5, 5], "source": [0, 0, 30, 20], "id": "m"})"
      << "\n";
  }
  auto src = make_folder_source(dir, dir / "boxes.jsonl");
  EXPECT_EQ(src->size(), 2);
  auto a = src->next();
  ASSERT_TRUE(a);
  EXPECT_EQ(a->image_bgr.cols, 30);
  EXPECT_EQ(a->references, std::vector<std::string>{"x"});
  auto m = src->next();
  ASSERT_TRUE(m);
  EXPECT_EQ(m->sample_id, "m");
  EXPECT_TRUE(m->image_bgr.empty());                               // unreadable: make_query rejects it,
  EXPECT_THROW(make_query(*m, "r", 1, 0), std::invalid_argument);  // the run goes on
  EXPECT_FALSE(src->next());
  {
    std::ofstream f(dir / "bad.jsonl");
    f << R"({"image": "a.png", "target": [1, 1, 5], "source": [0, 0, 30, 20]})"
      << "\n";
  }
  try {
    make_folder_source(dir, dir / "bad.jsonl");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.jsonl:1"), std::string::npos) << e.what();
  }
}

TEST(RunCapture, RefusesAnUnsafeRunIdBeforePublishing) {
  const auto dir = testing::temp_dir("capture-runid");
  const auto png = dir / "one.png";
  cv::imwrite(png.string(), cv::Mat(8, 8, CV_8UC3, cv::Scalar(1, 2, 3)));
  for (const std::string& bad : std::vector<std::string>{"..", "a/b", std::string(300, 'r')}) {
    auto source = make_image_source(png, Box{1, 1, 4, 4}, Box{0, 0, 8, 8});
    CaptureConfig c;
    c.run_id = bad;
    c.progress = false;
    c.handle_signals = false;
    c.common.partition = "capture-runid";
    try {
      run_capture(*source, c);
      ADD_FAILURE() << "run id '" << bad << "' was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()).rfind("--run-id", 0), 0u) << e.what();
    }
  }
}

TEST(ImageAndVideoSources, RepeatAndFrames) {
  const auto dir = testing::temp_dir("capture-video");
  cv::imwrite((dir / "one.png").string(), cv::Mat(24, 32, CV_8UC3, cv::Scalar(5, 6, 7)));
  auto img = make_image_source(dir / "one.png", {1, 1, 4, 4}, {0, 0, 32, 24}, 3);
  EXPECT_EQ(img->size(), 3);
  int n = 0;
  while (img->next()) ++n;
  EXPECT_EQ(n, 3);
  EXPECT_THROW(make_image_source(dir / "none.png", {}, {}, 1), std::runtime_error);

  const auto video = (dir / "clip.avi").string();
  {
    cv::VideoWriter w(video, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, cv::Size(64, 48));
    if (!w.isOpened()) GTEST_SKIP() << "OpenCV cannot write MJPG video here";
    for (int i = 0; i < 6; ++i) w.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(i * 40, 0, 0)));
  }
  auto v = make_video_source(video, {1, 1, 8, 8}, {0, 0, 64, 48}, 0, 2);
  int frames = 0;
  while (auto it = v->next()) {
    EXPECT_EQ(it->image_bgr.cols, 64);
    EXPECT_NO_THROW(make_query(*it, "r", frames, 0));
    ++frames;
  }
  EXPECT_EQ(frames, 3);  // every second of 6 frames
  EXPECT_THROW(make_video_source((dir / "none.avi").string(), {}, {}, 0, 1), std::runtime_error);
}

}  // namespace
}  // namespace aben::capture
