#include "aben/train/attention_figure.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

using aben::train::AttentionFigureInput;

namespace {

AttentionFigureInput make_input(int steps, int n) {
  AttentionFigureInput in;
  in.scene_bgr = cv::Mat(480, 640, CV_8UC3, cv::Scalar(90, 120, 150));
  in.target = {100, 120, 60, 80};
  in.source = {50, 200, 400, 200};
  for (int s = 0; s < steps; ++s) in.step_tokens.push_back(std::to_string(s).insert(0, 1, 'w'));
  in.generated = "bring me the blue glass";
  in.references = {"take the blue glass", "bring the glass"};
  in.map_h = 7;
  in.map_w = 7;
  in.visual_attention = Eigen::MatrixXf::Random(49, steps).cwiseAbs();
  in.linguistic_attention = Eigen::MatrixXf::Random(n, steps).cwiseAbs();
  return in;
}

}  // namespace

TEST(AttentionFigure, HasTheRequestedSizeAndAHeatmap) {
  auto in = make_input(8, 10);
  // One VAB map is a sharp peak at the top-left: JET turns it red there.
  in.visual_attention.col(0).setZero();
  in.visual_attention(0, 0) = 1;
  aben::train::AttentionFigureOptions opt;
  opt.visual_steps = {0, 2, 4, 7};
  const cv::Mat img = aben::train::draw_attention_figure(in, opt);
  EXPECT_EQ(img.cols, opt.width);
  EXPECT_EQ(img.rows, opt.height);
  EXPECT_EQ(img.type(), CV_8UC3);
  // Not a blank picture: many distinct colours.
  cv::Mat gray;
  cv::cvtColor(img, gray, cv::COLOR_BGR2GRAY);
  cv::Scalar mean, stddev;
  cv::meanStdDev(gray, mean, stddev);
  EXPECT_GT(stddev[0], 20.0);
}

TEST(AttentionFigure, ContextLabelsPointAtEarlierSubwords) {
  const std::vector<std::string> toks = {"bring", "me", "the", "glass"};
  EXPECT_EQ(aben::train::context_label(toks, 3, 9, 10), "the");  // most recent slot = previous step
  EXPECT_EQ(aben::train::context_label(toks, 3, 7, 10), "bring");
  EXPECT_EQ(aben::train::context_label(toks, 3, 6, 10), "[x_f]");  // before the sentence
  EXPECT_EQ(aben::train::default_visual_steps(10, 4), (std::vector<int>{0, 3, 6, 9}));
  EXPECT_EQ(aben::train::default_visual_steps(2, 4), (std::vector<int>{0, 1}));
}

TEST(AttentionFigure, RejectsInconsistentInputs) {
  auto in = make_input(5, 10);
  in.visual_attention = Eigen::MatrixXf::Ones(49, 4);
  EXPECT_THROW((void)aben::train::draw_attention_figure(in), std::invalid_argument);
  in = make_input(5, 10);
  in.map_w = 6;
  EXPECT_THROW((void)aben::train::draw_attention_figure(in), std::invalid_argument);
  in = make_input(5, 10);
  aben::train::AttentionFigureOptions opt;
  opt.linguistic_steps = {5};
  EXPECT_THROW((void)aben::train::draw_attention_figure(in, opt), std::invalid_argument);
  in.scene_bgr = cv::Mat();
  EXPECT_THROW((void)aben::train::draw_attention_figure(in), std::invalid_argument);
}

TEST(AttentionFigure, PosterizeKeepsTheTopBits) {
  cv::Mat img(2, 2, CV_8UC3, cv::Scalar(0, 130, 255));
  const cv::Mat p = aben::train::posterize(img, 4);
  EXPECT_EQ(p.at<cv::Vec3b>(0, 0), cv::Vec3b(8, 136, 248));
  EXPECT_THROW((void)aben::train::posterize(img, 0), std::invalid_argument);
}
