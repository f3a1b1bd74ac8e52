#include "aben/vision/preprocess.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace aben::vision {
namespace {

// A 4x3 RGB image whose pixel (y, x) is (10x + y, 100 + y, 200 + x).
cv::Mat ramp_image(int w = 4, int h = 3) {
  cv::Mat m(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) m.at<cv::Vec3b>(y, x) = cv::Vec3b(10 * x + y, 100 + y, 200 + x);
  return m;
}

TEST(Preprocess, PackNormalisesPerChannelInPixelOrder) {
  const cv::Mat img = ramp_image();
  Normalization n{{0.1f, 0.2f, 0.3f}, {0.5f, 0.25f, 2.0f}};
  nn::Mat<float> out(3, 12);
  pack_image(img, n, out);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 4; ++x) {
      const auto px = img.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(out(c, y * 4 + x), (px[c] / 255.0 - n.mean[c]) / n.std[c], 1e-5)
            << y << "," << x << "," << c;
    }
}

TEST(Preprocess, ImagenetStatistics) {
  const Normalization n = Normalization::imagenet();
  EXPECT_FLOAT_EQ(n.mean[0], 0.485f);
  EXPECT_FLOAT_EQ(n.std[2], 0.225f);
  cv::Mat white(1, 1, CV_8UC3, cv::Scalar(255, 255, 255));
  nn::Mat<float> out(3, 1);
  pack_image(white, n, out);
  EXPECT_NEAR(out(0, 0), (1 - 0.485) / 0.229, 1e-5);
  EXPECT_NEAR(out(1, 0), (1 - 0.456) / 0.224, 1e-5);
}

TEST(Preprocess, BgrToRgbSwapsChannelsZeroAndTwo) {
  const cv::Mat img = ramp_image();
  const cv::Mat rgb = bgr_to_rgb(img);
  EXPECT_EQ(rgb.at<cv::Vec3b>(2, 3)[0], img.at<cv::Vec3b>(2, 3)[2]);
  EXPECT_EQ(rgb.at<cv::Vec3b>(2, 3)[2], img.at<cv::Vec3b>(2, 3)[0]);
  EXPECT_EQ(rgb.at<cv::Vec3b>(2, 3)[1], img.at<cv::Vec3b>(2, 3)[1]);
  EXPECT_THROW(bgr_to_rgb(cv::Mat(2, 2, CV_8UC1)), std::invalid_argument);
}

TEST(Preprocess, BoxToRectCoversFractionalBoxAndClamps) {
  EXPECT_EQ(box_to_rect({1.5f, 0.2f, 2.0f, 1.0f}, 4, 3, "t"), cv::Rect(1, 0, 3, 2));
  // Partly outside: cut to the image.
  EXPECT_EQ(box_to_rect({-2.f, 1.f, 4.f, 10.f}, 4, 3, "t"), cv::Rect(0, 1, 2, 2));
  EXPECT_EQ(box_to_rect({0.f, 0.f, 4.f, 3.f}, 4, 3, "t"), cv::Rect(0, 0, 4, 3));
}

TEST(Preprocess, BadBoxesThrowNamingTheField) {
  auto message = [](const Box& b) {
    try {
      box_to_rect(b, 4, 3, "sample 7 target_box");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no throw");
  };
  EXPECT_NE(message({10.f, 0.f, 2.f, 2.f}).find("sample 7 target_box"),
            std::string::npos);  // entirely outside
  EXPECT_NE(message({0.f, 0.f, 0.f, 2.f}).find("non-positive"), std::string::npos);
  EXPECT_NE(message({NAN, 0.f, 1.f, 1.f}).find("non-finite"), std::string::npos);
  EXPECT_NE(message({1.f, 1.f, -1.f, 1.f}).find("sample 7 target_box"), std::string::npos);
}

TEST(Preprocess, CropIsAViewOfTheBoxPixels) {
  const cv::Mat img = ramp_image();
  const cv::Mat c = crop_box(img, {1.f, 1.f, 2.f, 2.f}, "box");
  ASSERT_EQ(c.size(), cv::Size(2, 2));
  EXPECT_EQ(c.at<cv::Vec3b>(0, 0), img.at<cv::Vec3b>(1, 1));
  EXPECT_EQ(c.at<cv::Vec3b>(1, 1), img.at<cv::Vec3b>(2, 2));
}

TEST(Preprocess, ResizeKeepsConstantColourAndSize) {
  cv::Mat img(37, 53, CV_8UC3, cv::Scalar(12, 34, 56));
  for (auto [w, h] : {std::pair{224, 224}, std::pair{7, 5}, std::pair{53, 37}}) {
    const cv::Mat r = resize_to(img, w, h);
    EXPECT_EQ(r.size(), cv::Size(w, h));
    EXPECT_EQ(r.at<cv::Vec3b>(h / 2, w / 2), cv::Vec3b(12, 34, 56));
  }
  EXPECT_THROW(resize_to(img, 0, 4), std::invalid_argument);
  EXPECT_THROW(resize_to(cv::Mat(), 4, 4), std::invalid_argument);
}

TEST(Preprocess, ResizeUpscalesBilinearly) {
  // 2x1 image, values 0 and 200 in red: bilinear upscale to 4x1 (half-pixel centres) gives
  // 0, 50, 150, 200.
  cv::Mat img(1, 2, CV_8UC3, cv::Scalar(0, 0, 0));
  img.at<cv::Vec3b>(0, 1) = cv::Vec3b(200, 0, 0);
  const cv::Mat r = resize_to(img, 4, 1);
  EXPECT_EQ(r.at<cv::Vec3b>(0, 0)[0], 0);
  EXPECT_EQ(r.at<cv::Vec3b>(0, 1)[0], 50);
  EXPECT_EQ(r.at<cv::Vec3b>(0, 2)[0], 150);
  EXPECT_EQ(r.at<cv::Vec3b>(0, 3)[0], 200);
}

TEST(Preprocess, CropsToTensorBatchesInSampleOrder) {
  cv::Mat img(20, 20, CV_8UC3, cv::Scalar(0, 0, 0));
  img(cv::Rect(0, 0, 10, 10)).setTo(cv::Scalar(255, 0, 0));    // red top-left
  img(cv::Rect(10, 10, 10, 10)).setTo(cv::Scalar(0, 0, 255));  // blue bottom-right
  const std::vector<Box> boxes{{0, 0, 10, 10}, {10, 10, 10, 10}};
  const InputSpec spec{4, 4, Normalization::unit()};
  const nn::Mat<float> t = crops_to_tensor(img, boxes, spec);
  ASSERT_EQ(t.rows(), 3);
  ASSERT_EQ(t.cols(), 32);
  for (int p = 0; p < 16; ++p) {
    EXPECT_FLOAT_EQ(t(0, p), 1.f);
    EXPECT_FLOAT_EQ(t(2, p), 0.f);
    EXPECT_FLOAT_EQ(t(0, 16 + p), 0.f);
    EXPECT_FLOAT_EQ(t(2, 16 + p), 1.f);
  }
  const std::vector<Box> bad{{0, 0, 10, 10}, {30, 30, 5, 5}};
  try {
    crops_to_tensor(img, bad, spec, "source_box");
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("source_box[1]"), std::string::npos) << e.what();
  }
}

TEST(Preprocess, ImagesToTensorRejectsWrongType) {
  std::vector<cv::Mat> imgs{cv::Mat(8, 8, CV_8UC3, cv::Scalar(1, 2, 3)), cv::Mat(8, 8, CV_32FC3)};
  EXPECT_THROW(images_to_tensor(imgs, InputSpec{4, 4, Normalization::unit()}), std::invalid_argument);
  imgs.pop_back();
  const nn::Mat<float> t = images_to_tensor(imgs, InputSpec{4, 4, Normalization::unit()});
  EXPECT_EQ(t.cols(), 16);
  EXPECT_NEAR(t(2, 5), 3.0 / 255.0, 1e-6);
}

}  // namespace
}  // namespace aben::vision
