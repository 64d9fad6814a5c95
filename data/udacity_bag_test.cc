#include "data/udacity_bag.h"

#include <cstdlib>

#include "absl/strings/str_cat.h"
#include "core/atomic_file.h"
#include "core/testing.h"
#include "data/dataset.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "data/udacity_bag_testing.h"
#include "rosbag/bag.h"

namespace carnet::data {
namespace {

using ::testing::HasSubstr;
using testing::kBagT0;
using testing::TestBagSpec;

constexpr int64_t kT0 = kBagT0;

std::string MakeBag(const std::string& name, const TestBagSpec& spec) {
  const std::string path = TestTempDir(name + ".bag");
  EXPECT_TRUE(testing::WriteTestBag(path, spec)) << path;
  return path;
}

absl::Status Import(const std::string& bag, const std::string& out, ImportStats* stats) {
  UdacityBagOptions o;
  o.cameras = {"center", "left"};
  o.size = 4;
  WriterOptions w;
  w.overwrite = true;
  auto writer = DatasetWriter::Create(out, UdacitySchema({"front", "left"}, 4), {"udacity_bag", "", 0}, w);
  if (!writer.ok()) return writer.status();
  if (absl::Status s = ImportUdacityBag(bag, "bag", o, **writer, stats); !s.ok()) return s;
  return (*writer)->Finish();
}

TEST(UdacityBagTest, ImportsEveryCompressionIdentically) {
  std::string first_manifest;
  std::vector<size_t> bag_sizes;
  for (uint32_t compression : {rosbag::compression::Uncompressed, rosbag::compression::BZ2, rosbag::compression::LZ4}) {
    SCOPED_TRACE(compression);
    TestBagSpec spec;
    spec.compression = compression;
    const std::string bag = MakeBag(absl::StrCat("ok_", compression), spec);
    bag_sizes.push_back(ReadFile(bag)->size());
    const std::string out = TestTempDir(absl::StrCat("bag_out_", compression));
    ImportStats stats;
    const absl::Status st = Import(bag, out, &stats);
    ASSERT_TRUE(st.ok()) << st;
    EXPECT_EQ(stats.frames, 3);
    EXPECT_EQ(stats.first_stamp_ns, kT0);  // header stamps, not bag times (+1 us)
    EXPECT_EQ(stats.max_gap_ns["/left_camera/image_color"], 90000000);  // +0 -> +90 ms
    EXPECT_EQ(stats.max_gap_ns["/vehicle/brake_report pedal_output"], 140000000);  // +200 -> +60
    EXPECT_EQ(stats.max_gap_ns["/vehicle/steering_report steering_wheel_angle"], 20000000);
    auto ds = Dataset::Open(out);
    ASSERT_TRUE(ds.ok()) << ds.status();
    const float expected[3][4] = {
        {0.0f, 0.1f, 1.0f, 5.0f},   // throttle 0.154 -> 0; steer 1.48 / 14.8; brake 0.2 -> 1
        {0.5f, -0.2f, 1.0f, 6.0f},  // +100: throttle +110 (0.155); steering +120
        {1.0f, 0.0f, 1.0f, 7.0f},   // +200: throttle +205 (0.3); steering +190
    };
    for (int t = 0; t < 3; ++t) {
      float row[7];
      ASSERT_TRUE((*ds)->ReadSensors(0, t, row).ok());
      for (int c = 0; c < 4; ++c) EXPECT_FLOAT_EQ(row[c], expected[t][c]) << "step " << t << " column " << c;
      uint8_t px[16];
      ASSERT_TRUE((*ds)->ReadGray(0, t, 0, px).ok());
      EXPECT_EQ(px[0], 40 * (t + 1));
      EXPECT_EQ(px[15], 40 * (t + 1));
      ASSERT_TRUE((*ds)->ReadGray(0, t, 1, px).ok());
      // rgb8 decoded as RGB: gray = 0.299 R + 0.587 G + 0.114 B.
      const int r = t == 2 ? 100 : 200;
      EXPECT_NEAR(px[5], 0.299 * r + 0.587 * 100, 1.0) << "step " << t;
    }
    const std::string manifest = *ReadFile(out + "/manifest.json");
    if (first_manifest.empty()) first_manifest = manifest;
    EXPECT_EQ(manifest, first_manifest);  // same checksums: same bytes
  }
  // The chunks really were stored three different ways.
  EXPECT_NE(bag_sizes[0], bag_sizes[1]);
  EXPECT_NE(bag_sizes[0], bag_sizes[2]);
  EXPECT_NE(bag_sizes[1], bag_sizes[2]);
}

TEST(UdacityBagTest, ClearErrors) {
  ImportStats stats;
  {
    TestBagSpec spec;
    spec.with_brake = false;
    const absl::Status st = Import(MakeBag("no_brake", spec), TestTempDir("e1"), &stats);
    EXPECT_THAT(std::string(st.message()), HasSubstr("no_brake.bag: missing topic /vehicle/brake_report; the bag has: "));
  }
  {
    TestBagSpec spec;
    spec.out_of_order = true;
    const absl::Status st = Import(MakeBag("disorder", spec), TestTempDir("e2"), &stats);
    EXPECT_THAT(std::string(st.message()),
                HasSubstr(absl::StrCat("/center_camera/image_color/compressed: out-of-order stamps: image 2 has stamp ",
                                       kT0 + 50000000, " ns")));
  }
  {
    TestBagSpec spec;
    spec.junk_image = true;
    const absl::Status st = Import(MakeBag("junk", spec), TestTempDir("e3"), &stats);
    EXPECT_THAT(std::string(st.message()),
                HasSubstr(absl::StrCat("/center_camera/image_color/compressed stamp ", kT0 + 100000000,
                                       ": undecodable image: cv::imdecode failed on 4 bytes of format \"png\"")));
  }
  EXPECT_THAT(std::string(Import(TestTempDir("nonexistent.bag"), TestTempDir("e4"), &stats).message()),
              HasSubstr("cannot open bag"));
}

}  // namespace
}  // namespace carnet::data
