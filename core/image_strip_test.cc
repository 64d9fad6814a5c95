#include "core/image_strip.h"

#include <torch/types.h>

#include <cstdlib>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/atomic_file.h"
#include "core/testing.h"

namespace carnet {
namespace {

TEST(ImageStripTest, StripPlacesTilesInRowsWithLabels) {
  cv::Mat black(32, 32, CV_8UC1, cv::Scalar(0));
  cv::Mat gray(32, 32, CV_8UC1, cv::Scalar(128));
  cv::Mat red(16, 16, CV_8UC3, cv::Scalar(0, 0, 255));
  auto strip = ComposeStrip({{"input", {black, gray}}, {"reconstruction", {red}}}, LabelledStripStyle(64));
  ASSERT_TRUE(strip.ok()) << strip.status();
  // Label column 150, two columns of 64 + 4, rows of 64 + 4 plus a top gap.
  EXPECT_EQ(strip->cols, 150 + 2 * 68);
  EXPECT_EQ(strip->rows, 2 * 68 + 4);
  EXPECT_EQ(strip->at<cv::Vec3b>(4 + 10, 150 + 10), cv::Vec3b(0, 0, 0));
  EXPECT_EQ(strip->at<cv::Vec3b>(4 + 63, 150 + 68 + 63), cv::Vec3b(128, 128, 128));
  EXPECT_EQ(strip->at<cv::Vec3b>(72 + 30, 150 + 30), cv::Vec3b(0, 0, 255));
  EXPECT_EQ(strip->at<cv::Vec3b>(72 + 30, 150 + 68 + 30), cv::Vec3b(255, 255, 255));  // missing tile: blank
  EXPECT_FALSE(ComposeStrip({}, LabelledStripStyle(64)).ok());
}

TEST(ImageStripTest, LongStripLabelsWrapInsideTheLabelColumn) {
  cv::Mat gray(32, 32, CV_8UC1, cv::Scalar(128));
  auto strip = ComposeStrip({{"CARNet (latent size = 128) + Conv. self-attention", {gray}}}, LabelledStripStyle(96));
  ASSERT_TRUE(strip.ok()) << strip.status();
  EXPECT_EQ(strip->cols, 150 + 100);  // the label column does not grow
  // Ink on more than one text line: dark pixels above and below the middle.
  cv::Mat label_column;
  cv::cvtColor((*strip)(cv::Rect(0, 0, 150, strip->rows)), label_column, cv::COLOR_BGR2GRAY);
  const int middle = 4 + 96 / 2;
  EXPECT_GT(cv::countNonZero(label_column(cv::Rect(0, 4, 150, middle - 8)) < 128), 0);
  EXPECT_GT(cv::countNonZero(label_column(cv::Rect(0, middle + 8, 150, 96 / 2 - 8)) < 128), 0);
}

TEST(ImageStripTest, FrameStripIsGrayRowsOfFramesTwoPixelsApart) {
  const at::Tensor a = torch::full({3, 1, 8, 6}, 0.5), b = torch::ones({2, 1, 8, 6});
  const std::string png = TestTempDir("samples/frames.png");
  ASSERT_TRUE(WriteFrameStrip(png, {a, b}).ok());
  const cv::Mat strip = cv::imread(png, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(strip.channels(), 1);
  EXPECT_EQ(strip.rows, 2 * 8 + 2);
  EXPECT_EQ(strip.cols, 3 * 6 + 2 * 2);
  EXPECT_EQ(strip.at<uint8_t>(0, 0), 128);     // round(0.5 * 255)
  EXPECT_EQ(strip.at<uint8_t>(8, 0), 255);     // the gap between rows
  EXPECT_EQ(strip.at<uint8_t>(10, 8), 255);    // row 2, frame 2
  EXPECT_EQ(strip.at<uint8_t>(10, 16), 255);   // row 2 has no third frame: blank
  EXPECT_FALSE(WriteFrameStrip(png, {a, torch::ones({2, 1, 4, 6})}).ok());
  EXPECT_FALSE(WriteFrameStrip(png, {}).ok());
}

TEST(ImageStripTest, CaptionsAreDrawnOnTheirTiles) {
  const cv::Mat frame(20, 30, CV_8UC1, cv::Scalar(0));
  StripStyle style;
  style.color = true;
  auto strip = ComposeStrip({{"", {frame, frame}, {"t=0", "t=9"}}}, style);
  ASSERT_TRUE(strip.ok()) << strip.status();
  EXPECT_EQ(strip->cols, 2 * 30 + 2);
  EXPECT_EQ(strip->rows, 20);
  EXPECT_GT(cv::countNonZero(cv::Mat((*strip)(cv::Rect(0, 0, 30, 12)).reshape(1)) > 0), 0);  // ink
  EXPECT_FALSE(ComposeStrip({{"", {frame}, {"a", "b"}}}, style).ok());
  style.color = false;
  EXPECT_FALSE(ComposeStrip({{"", {cv::Mat(4, 4, CV_8UC3)}, {}}}, style).ok());  // colour on gray
}

}  // namespace
}  // namespace carnet
