#include "data/udacity_csv.h"

#include <sys/stat.h>

#include <cstdlib>
#include <fstream>

#include "absl/strings/str_cat.h"
#include "core/testing.h"
#include "data/dataset.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "opencv2/imgcodecs.hpp"

namespace carnet::data {
namespace {

using ::testing::HasSubstr;

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

// A 12x8 BGR image, uniform gray level `v`, so its grayscale is exactly v.
cv::Mat Uniform(int v) { return cv::Mat(8, 12, CV_8UC3, cv::Scalar(v, v, v)); }

// rostopic form: 3 center PNGs at 1000, 2000, 3000 ns (+ a JPEG left camera).
std::string MakeRostopicTree(const std::string& name) {
  const std::string dir = TestTempDir(name);
  ::mkdir(dir.c_str(), 0755);
  ::mkdir((dir + "/center").c_str(), 0755);
  ::mkdir((dir + "/left").c_str(), 0755);
  for (int i = 1; i <= 3; ++i) cv::imwrite(absl::StrCat(dir, "/center/", i * 1000, ".png"), Uniform(40 * i));
  cv::imwrite(dir + "/left/1900.jpg", Uniform(200));
  WriteText(dir + "/center/notes.txt", "not an image");
  WriteText(dir + "/steering_report.csv",
            "%time,field.header.seq,field.steering_wheel_angle,field.steering_wheel_cmd,field.speed\n"
            "900,1,1.48,0,5.0\n"
            "2100,2,-0.74,0,6.0\n"
            "3050,3,0.0,0,7.0\n");
  WriteText(dir + "/throttle_report.csv",
            "%time,field.header.seq,field.pedal_input,field.pedal_cmd,field.pedal_output\n"
            "1000,1,0,0,0.154\n"
            "2000,2,0,0,0.155\n"
            "3200,3,0,0,0.3\n");
  WriteText(dir + "/brake_report.csv",
            "%time,field.header.seq,field.pedal_input,field.pedal_cmd,field.pedal_output\n"
            "1500,1,0,0,0.155\n"
            "2600,2,0,0,0.1\n");
  return dir;
}

TEST(UdacityCsvTest, RostopicFormImportsNearestQuantisedSamples) {
  const std::string src = MakeRostopicTree("rostopic_tree");
  const std::string out = TestTempDir("rostopic_out");
  UdacityCsvOptions o;
  o.size = 4;
  o.cameras = {"center", "left"};
  auto writer = DatasetWriter::Create(out, UdacitySchema(UdacityCameraNames(o.cameras), o.size), {"udacity_csv", "", 0});
  ASSERT_TRUE(writer.ok());
  ImportStats stats;
  absl::Status st = ImportUdacityCsv(src, "drive0", o, **writer, &stats);
  ASSERT_TRUE(st.ok()) << st;
  ASSERT_TRUE((*writer)->Finish().ok());
  EXPECT_EQ(stats.frames, 3);
  EXPECT_EQ(stats.max_gap_ns[src + "/throttle_report.csv field.pedal_output"], 200);  // 3000 -> 3200
  EXPECT_EQ(stats.max_gap_ns[src + "/brake_report.csv field.pedal_output"], 500);
  EXPECT_EQ(stats.max_gap_ns[src + "/left"], 1100);  // 3000 -> 1900
  auto ds = Dataset::Open(out);
  ASSERT_TRUE(ds.ok()) << ds.status();
  EXPECT_EQ((*ds)->schema().cameras, (std::vector<std::string>{"front", "left"}));
  EXPECT_EQ((*ds)->schema().width, 4);
  const float expected[3][4] = {
      // throttle (0.154, 0.155, 0.3), steer (/14.8), brake (0.155 | 0.1), speed
      {0.0f, 0.1f, 1.0f, 5.0f},
      {0.5f, -0.05f, 1.0f, 6.0f},  // 2000: brake 1500 (gap 500) beats 2600 (600)
      {1.0f, 0.0f, 0.0f, 7.0f},
  };
  for (int t = 0; t < 3; ++t) {
    float row[7];
    ASSERT_TRUE((*ds)->ReadSensors(0, t, row).ok());
    for (int c = 0; c < 4; ++c) EXPECT_FLOAT_EQ(row[c], expected[t][c]) << "step " << t << " column " << c;
    uint8_t px[16];
    ASSERT_TRUE((*ds)->ReadGray(0, t, 0, px).ok());
    for (uint8_t p : px) EXPECT_EQ(p, 40 * (t + 1));  // PNG: exact
    ASSERT_TRUE((*ds)->ReadGray(0, t, 1, px).ok());
    EXPECT_NEAR(px[5], 200, 2);  // the one JPEG left frame, for every step
  }
}

TEST(UdacityCsvTest, InterpolatedForm) {
  const std::string dir = TestTempDir("interp_tree");
  ::mkdir(dir.c_str(), 0755);
  ::mkdir((dir + "/center").c_str(), 0755);
  cv::imwrite(dir + "/center/10.png", Uniform(30));
  cv::imwrite(dir + "/center/30.png", Uniform(60));
  WriteText(dir + "/interpolated.csv",
            "index,timestamp,width,height,frame_id,filename,angle,torque,speed,lat,long,alt\n"
            "0,10,12,8,center_camera,center/10.png,2.96,0,3.5,0,0,0\n"
            "1,20,12,8,left_camera,left/20.png,0.5,0,3.6,0,0,0\n"
            "2,30,12,8,center_camera,center/30.png,-1.48,0,3.7,0,0,0\n");
  UdacityCsvOptions o;
  o.size = 2;
  const std::string out = TestTempDir("interp_out");
  {
    auto writer = DatasetWriter::Create(out, UdacitySchema({"front"}, 2), {"udacity_csv", "", 0});
    ImportStats stats;
    const absl::Status st = ImportUdacityCsv(dir, "d", o, **writer, &stats);
    EXPECT_THAT(std::string(st.message()), HasSubstr("missing topic: " + dir + "/throttle_report.csv does not exist"));
  }
  o.missing_pedals_as_zero = true;
  WriterOptions w;
  w.overwrite = true;
  auto writer = DatasetWriter::Create(out, UdacitySchema({"front"}, 2), {"udacity_csv", "", 0}, w);
  ImportStats stats;
  ASSERT_TRUE(ImportUdacityCsv(dir, "d", o, **writer, &stats).ok());
  ASSERT_TRUE((*writer)->Finish().ok());
  auto ds = Dataset::Open(out);
  ASSERT_TRUE(ds.ok());
  ASSERT_EQ((*ds)->total_steps(), 2);
  float row[7];
  ASSERT_TRUE((*ds)->ReadSensors(0, 1, row).ok());
  EXPECT_FLOAT_EQ(row[1], -0.1f);
  EXPECT_FLOAT_EQ(row[3], 3.7f);
  EXPECT_EQ(row[0], 0.0f);
  uint8_t px[4];
  ASSERT_TRUE((*ds)->ReadGray(0, 1, 0, px).ok());
  EXPECT_EQ(px[3], 60);
}

TEST(UdacityCsvTest, ClearErrors) {
  UdacityCsvOptions o;
  o.size = 4;
  auto import = [&](const std::string& src) {
    auto writer = DatasetWriter::Create(TestTempDir(src.substr(src.rfind('/') + 1) + "_out"), UdacitySchema({"front"}, 4),
                                        {"udacity_csv", "", 0});
    ImportStats stats;
    return ImportUdacityCsv(src, "x", o, **writer, &stats);
  };
  {
    const std::string src = MakeRostopicTree("err_order");
    WriteText(src + "/throttle_report.csv", "%time,field.pedal_output\n1000,0.1\n900,0.2\n");
    EXPECT_THAT(std::string(import(src).message()),
                HasSubstr("throttle_report.csv field.pedal_output: out-of-order stamps: sample 1 has stamp 900 ns"));
  }
  {
    const std::string src = MakeRostopicTree("err_missing");
    std::remove((src + "/brake_report.csv").c_str());
    EXPECT_THAT(std::string(import(src).message()), HasSubstr("missing topic: " + src + "/brake_report.csv"));
  }
  {
    const std::string src = MakeRostopicTree("err_column");
    WriteText(src + "/steering_report.csv", "%time,field.speed\n1000,1\n");
    EXPECT_THAT(std::string(import(src).message()), HasSubstr("no column \"field.steering_wheel_angle\""));
  }
  {
    const std::string src = MakeRostopicTree("err_image");
    WriteText(src + "/center/2000.png", "this is not a png");
    EXPECT_THAT(std::string(import(src).message()),
                HasSubstr(src + "/center stamp 2000: undecodable image: OpenCV cannot decode"));
  }
  {
    const std::string src = MakeRostopicTree("err_number");
    WriteText(src + "/brake_report.csv", "%time,field.pedal_output\n1000,abc\n");
    EXPECT_THAT(std::string(import(src).message()), HasSubstr("line 2 column field.pedal_output: \"abc\" is not a number"));
  }
  // Non-finite values are refused wherever they are, also in rows that are
  // not the nearest sample of any camera frame (far past the last image).
  for (const char* bad : {"nan", "NaN", "inf", "-inf"}) {
    const std::string src = MakeRostopicTree(absl::StrCat("err_finite_", bad[0] == '-' ? "minf" : bad));
    WriteText(src + "/throttle_report.csv",
              absl::StrCat("%time,field.pedal_output\n1000,0.1\n2000,0.2\n99000000000,", bad, "\n"));
    EXPECT_THAT(std::string(import(src).message()),
                HasSubstr(absl::StrCat("throttle_report.csv line 4 column field.pedal_output: \"", bad,
                                       "\" is not finite")));
  }
}

}  // namespace
}  // namespace carnet::data
