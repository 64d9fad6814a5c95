#include "data/udacity_common.h"

#include <cmath>
#include <cstdlib>

#include "absl/strings/str_cat.h"
#include "core/testing.h"
#include "data/dataset.h"
#include "gtest/gtest.h"
#include "opencv2/imgproc.hpp"

namespace carnet::data {
namespace {

TEST(UdacityCommonTest, ThrottleBinsEveryEdge) {
  EXPECT_EQ(QuantizeThrottle(0.0), 0.0f);
  EXPECT_EQ(QuantizeThrottle(std::nextafter(0.155, 0.0)), 0.0f);
  EXPECT_EQ(QuantizeThrottle(0.155), 0.5f);
  EXPECT_EQ(QuantizeThrottle(std::nextafter(0.3, 0.0)), 0.5f);
  EXPECT_EQ(QuantizeThrottle(0.3), 1.0f);
  EXPECT_EQ(QuantizeThrottle(0.5), 1.0f);
  EXPECT_EQ(QuantizeThrottle(-0.01), 0.0f);
}

TEST(UdacityCommonTest, BrakeAndSteering) {
  EXPECT_EQ(QuantizeBrake(std::nextafter(0.155, 0.0)), 0.0f);
  EXPECT_EQ(QuantizeBrake(0.155), 1.0f);
  EXPECT_EQ(QuantizeBrake(0.0), 0.0f);
  EXPECT_EQ(QuantizeBrake(0.5), 1.0f);
  EXPECT_FLOAT_EQ(NormalizeSteering(14.8), 1.0f);
  EXPECT_FLOAT_EQ(NormalizeSteering(-7.4), -0.5f);
}

TEST(UdacityCommonTest, NearestSampleAndValidation) {
  TimeSeries s{"/t", {10, 20, 40}, {1, 2, 3}};
  EXPECT_TRUE(s.Validate().ok());
  EXPECT_EQ(s.Nearest(0), 0u);
  EXPECT_EQ(s.Nearest(14), 0u);
  EXPECT_EQ(s.Nearest(15), 0u);  // tie: the earlier one
  EXPECT_EQ(s.Nearest(16), 1u);
  EXPECT_EQ(s.Nearest(31), 2u);
  EXPECT_EQ(s.Nearest(99), 2u);
  TimeSeries bad{"/vehicle/brake_report", {10, 30, 20}, {0, 0, 0}};
  EXPECT_EQ(bad.Validate().message(),
            "/vehicle/brake_report: out-of-order stamps: sample 2 has stamp 20 ns, earlier than sample 1's 30 ns");
  TimeSeries empty{"/vehicle/throttle_report", {}, {}};
  EXPECT_EQ(empty.Validate().message(), "missing topic /vehicle/throttle_report: no samples");
  // A non-finite value anywhere (here the last sample, nearest no frame of
  // interest) is refused, whichever reader filled the series.
  TimeSeries nan{"/vehicle/steering_report", {10, 20, 40}, {1, 2, std::nan("")}};
  EXPECT_EQ(nan.Validate().message(), "/vehicle/steering_report: sample 2 (stamp 40 ns) is nan, not finite");
  TimeSeries inf{"/vehicle/steering_report", {10, 20}, {HUGE_VAL, 2}};
  EXPECT_EQ(inf.Validate().message(), "/vehicle/steering_report: sample 0 (stamp 10 ns) is inf, not finite");
}

TEST(UdacityCommonTest, ToGrayIsNearestResize) {
  cv::Mat bgr(2, 4, CV_8UC3);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 4; ++x) bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(10 * x, 20 * y, 30);
  auto g = ToGray(bgr, 8);
  ASSERT_TRUE(g.ok());
  ASSERT_EQ(g->rows, 8);
  cv::Mat expected_gray;
  cv::cvtColor(bgr, expected_gray, cv::COLOR_BGR2GRAY);
  // Nearest: output (y, x) takes input (y / 4, x / 2).
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) EXPECT_EQ(g->at<uint8_t>(y, x), expected_gray.at<uint8_t>(y / 4, x / 2));
  EXPECT_FALSE(ToGray(cv::Mat(), 8).ok());
}

TEST(UdacityCommonTest, WritesOneLogWithNearestSamplesAndGaps) {
  const std::string dir = TestTempDir("udacity_common");
  auto writer = DatasetWriter::Create(dir, UdacitySchema({"front", "left"}, 4), {"udacity_csv", "", 0});
  ASSERT_TRUE(writer.ok());
  auto camera = [](std::string name, std::vector<int64_t> stamps, int base) {
    CameraStream c;
    c.name = name;
    c.topic = "/" + name;
    c.stamps_ns = stamps;
    c.decode = [base](size_t i) -> absl::StatusOr<cv::Mat> {
      return cv::Mat(3, 3, CV_8UC1, cv::Scalar(base + static_cast<int>(i)));
    };
    return c;
  };
  std::vector<CameraStream> cams = {camera("front", {100, 200, 300}, 10), camera("left", {90, 260}, 50)};
  UdacitySensors s;
  s.steering_wheel_angle = {"/steer", {0, 210, 290}, {1.48, -2.96, 0.0}};
  s.speed = {"/speed", {0, 210, 290}, {1, 2, 3}};
  s.throttle_pedal = {"/throttle", {100, 150, 305}, {0.2, 0.31, 0.1}};
  s.brake_pedal = {"/brake", {200}, {0.16}};
  ImportStats stats;
  ASSERT_TRUE(WriteUdacityLog(**writer, "bag0", cams, s, 4, &stats).ok());
  ASSERT_TRUE((*writer)->Finish().ok());
  EXPECT_EQ(stats.frames, 3);
  EXPECT_EQ(stats.max_gap_ns["/left"], 60);    // front 200 -> left 260 (not 90)
  EXPECT_EQ(stats.max_gap_ns["/steer"], 100);  // 100 -> 0
  EXPECT_EQ(stats.max_gap_ns["/brake"], 100);
  auto ds = Dataset::Open(dir);
  ASSERT_TRUE(ds.ok());
  float row[7];
  uint8_t px[16];
  // step 1 (t = 200): steer sample 210 (-2.96), throttle 150 (0.31 -> 1), brake 0.16 -> 1.
  ASSERT_TRUE((*ds)->ReadSensors(0, 1, row).ok());
  EXPECT_EQ(row[0], 1.0f);
  EXPECT_FLOAT_EQ(row[1], -0.2f);
  EXPECT_EQ(row[2], 1.0f);
  EXPECT_EQ(row[3], 2.0f);
  EXPECT_FLOAT_EQ(row[5], 0.31f);
  ASSERT_TRUE((*ds)->ReadGray(0, 1, 1, px).ok());
  EXPECT_EQ(px[0], 51);  // left image 1 (stamp 260)
  ASSERT_TRUE((*ds)->ReadGray(0, 2, 0, px).ok());
  EXPECT_EQ(px[15], 12);
  // step 0 (t = 100): throttle 0.2 -> 0.5, steer 1.48 / 14.8.
  ASSERT_TRUE((*ds)->ReadSensors(0, 0, row).ok());
  EXPECT_EQ(row[0], 0.5f);
  EXPECT_FLOAT_EQ(row[1], 0.1f);
}

TEST(UdacityCommonTest, ErrorsNameTopicAndStamp) {
  auto writer = DatasetWriter::Create(TestTempDir("udacity_err"),
                                      UdacitySchema({"front"}, 4), {"udacity_csv", "", 0});
  ASSERT_TRUE(writer.ok());
  CameraStream c;
  c.name = "front";
  c.topic = "/center_camera/image_color/compressed";
  c.stamps_ns = {100, 200};
  c.decode = [](size_t i) -> absl::StatusOr<cv::Mat> {
    if (i == 1) return absl::InvalidArgumentError("cv::imdecode failed on 12 bytes");
    return cv::Mat(4, 4, CV_8UC1, cv::Scalar(0));
  };
  UdacitySensors s;
  s.steering_wheel_angle = s.speed = s.throttle_pedal = s.brake_pedal = {"/x", {0}, {0}};
  ImportStats stats;
  const absl::Status st = WriteUdacityLog(**writer, "a", {c}, s, 4, &stats);
  EXPECT_EQ(st.message(),
            "/center_camera/image_color/compressed stamp 200: undecodable image: cv::imdecode failed on 12 bytes");
  c.stamps_ns = {200, 100};
  EXPECT_EQ(WriteUdacityLog(**writer, "b", {c}, s, 4, &stats).message(),
            "/center_camera/image_color/compressed: out-of-order stamps: image 1 has stamp 100 ns, not after image "
            "0's 200 ns");
  c.stamps_ns = {100};
  s.brake_pedal = {"/vehicle/brake_report", {}, {}};
  EXPECT_EQ(WriteUdacityLog(**writer, "c", {c}, s, 4, &stats).message(),
            "missing topic /vehicle/brake_report: no samples");
}

}  // namespace
}  // namespace carnet::data
