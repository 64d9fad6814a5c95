#include "data/udacity_bag.h"

#include <cstdlib>
#include <cstring>

#include "absl/strings/str_cat.h"
#include "core/atomic_file.h"
#include "data/dataset.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "opencv2/imgcodecs.hpp"
#include "rosbag/bag.h"

namespace carnet::data::testing_raw {

// A message that is already serialized: lets the test write any type and
// definition into a bag (the bag stores the definition per connection).
struct RawMessage {
  std::string datatype, definition;
  std::vector<uint8_t> bytes;
};

}  // namespace carnet::data::testing_raw

namespace ros {
namespace message_traits {
using carnet::data::testing_raw::RawMessage;
template <>
struct MD5Sum<RawMessage> {
  static const char* value(const RawMessage&) { return "*"; }  // no checksum is relied on
};
template <>
struct DataType<RawMessage> {
  static const char* value(const RawMessage& m) { return m.datatype.c_str(); }
};
template <>
struct Definition<RawMessage> {
  static const char* value(const RawMessage& m) { return m.definition.c_str(); }
};
}  // namespace message_traits
namespace serialization {
template <>
struct Serializer<carnet::data::testing_raw::RawMessage> {
  template <typename Stream>
  static void write(Stream& s, const carnet::data::testing_raw::RawMessage& m) {
    std::memcpy(s.advance(static_cast<uint32_t>(m.bytes.size())), m.bytes.data(), m.bytes.size());
  }
  static uint32_t serializedLength(const carnet::data::testing_raw::RawMessage& m) {
    return static_cast<uint32_t>(m.bytes.size());
  }
};
}  // namespace serialization
}  // namespace ros

namespace carnet::data {
namespace {

using ::testing::HasSubstr;
using testing_raw::RawMessage;

std::string TempDir(const std::string& name) {
  const char* base = std::getenv("TEST_TMPDIR");
  return absl::StrCat(base != nullptr ? base : "/tmp", "/", name);
}

struct Bytes {
  std::vector<uint8_t> b;
  template <typename T>
  Bytes& put(T v) {
    const size_t n = b.size();
    b.resize(n + sizeof(T));
    std::memcpy(b.data() + n, &v, sizeof(T));
    return *this;
  }
  Bytes& str(const std::string& s) {
    put<uint32_t>(static_cast<uint32_t>(s.size()));
    b.insert(b.end(), s.begin(), s.end());
    return *this;
  }
  Bytes& blob(const std::vector<uint8_t>& d) {
    put<uint32_t>(static_cast<uint32_t>(d.size()));
    b.insert(b.end(), d.begin(), d.end());
    return *this;
  }
  Bytes& header(int64_t stamp_ns) {
    return put<uint32_t>(0).put<uint32_t>(static_cast<uint32_t>(stamp_ns / 1000000000))
        .put<uint32_t>(static_cast<uint32_t>(stamp_ns % 1000000000)).str("f");
  }
};

const std::string kHeader =
    "================================================================================\n"
    "MSG: std_msgs/Header\nuint32 seq\ntime stamp\nstring frame_id\n";
// An older and a newer layout (the newer adds fields before pedal_output).
const std::string kThrottleDef = "Header header\nfloat32 pedal_input\nfloat32 pedal_cmd\nfloat32 pedal_output\n" + kHeader;
const std::string kBrakeDef =
    "Header header\nfloat32 pedal_input\nfloat32 pedal_cmd\nuint8 pedal_cmd_type\nfloat32 torque_input\n"
    "float32 pedal_output\nbool enabled\n" + kHeader;
const std::string kSteeringDef =
    "Header header\nfloat32 steering_wheel_angle\nfloat32 steering_wheel_angle_cmd\nfloat32 steering_wheel_torque\n"
    "float32 speed\nbool enabled\n" + kHeader;
const std::string kCompressedDef = "Header header\nstring format\nuint8[] data\n" + kHeader;
const std::string kImageDef =
    "Header header\nuint32 height\nuint32 width\nstring encoding\nuint8 is_bigendian\nuint32 step\nuint8[] data\n" +
    kHeader;

constexpr int64_t kT0 = 1479424215000000000;  // stamps: kT0 + offsets in ns

cv::Mat Uniform(int v) { return cv::Mat(6, 8, CV_8UC3, cv::Scalar(v, v, v)); }

struct BagSpec {
  uint32_t compression = rosbag::compression::Uncompressed;
  bool with_brake = true;
  bool out_of_order = false;
  bool junk_image = false;
};

void Write(rosbag::Bag& bag, const std::string& topic, int64_t t, const std::string& type, const std::string& def,
           const Bytes& bytes) {
  RawMessage m{type, def, bytes.b};
  ros::Time time;
  time.fromNSec(static_cast<uint64_t>(t));
  bag.write(topic, time, m);
}

std::string MakeBag(const std::string& name, const BagSpec& spec) {
  const std::string path = TempDir(name + ".bag");
  rosbag::Bag bag;
  bag.open(path, rosbag::bagmode::Write);
  bag.setCompression(static_cast<rosbag::compression::CompressionType>(spec.compression));
  // Center: PNGs of gray 40, 80, 120 at +0, +100, +200 ms (the reference).
  const int64_t center[3] = {0, 100000000, spec.out_of_order ? 50000000 : 200000000};
  for (int i = 0; i < 3; ++i) {
    std::vector<uint8_t> png;
    cv::imencode(".png", Uniform(40 * (i + 1)), png);
    if (spec.junk_image && i == 1) png = {1, 2, 3, 4};
    // Bag (receive) times always increase; header stamps may not.
    Write(bag, "/center_camera/image_color/compressed", kT0 + i * 100000000 + 1000, "sensor_msgs/CompressedImage",
          kCompressedDef, Bytes().header(kT0 + center[i]).str("png").blob(png));
  }
  // Left: raw rgb8 images at +90 ms (R=200,G=100,B=0) and +210 ms.
  for (int i = 0; i < 2; ++i) {
    std::vector<uint8_t> rgb(6 * 8 * 3);
    for (size_t p = 0; p < rgb.size(); p += 3) {
      rgb[p] = static_cast<uint8_t>(200 - 100 * i);
      rgb[p + 1] = 100;
      rgb[p + 2] = 0;
    }
    const int64_t t = kT0 + 90000000 + i * 120000000;
    Write(bag, "/left_camera/image_color", t, "sensor_msgs/Image", kImageDef,
          Bytes().header(t).put<uint32_t>(6).put<uint32_t>(8).str("rgb8").put<uint8_t>(0).put<uint32_t>(24).blob(rgb));
  }
  // Steering at +0, +120, +190 ms; throttle at +10, +110, +205; brake at +60.
  const float angles[3] = {1.48f, -2.96f, 0.0f};
  for (int i = 0; i < 3; ++i) {
    const int64_t t = kT0 + std::vector<int64_t>{0, 120000000, 190000000}[i];
    Write(bag, "/vehicle/steering_report", t, "dbw_mkz_msgs/SteeringReport", kSteeringDef,
          Bytes().header(t).put(angles[i]).put(0.f).put(0.f).put(5.0f + i).put<uint8_t>(1));
  }
  const float pedals[3] = {0.154f, 0.155f, 0.3f};
  for (int i = 0; i < 3; ++i) {
    const int64_t t = kT0 + std::vector<int64_t>{10000000, 110000000, 205000000}[i];
    Write(bag, "/vehicle/throttle_report", t, "dbw_mkz_msgs/ThrottleReport", kThrottleDef,
          Bytes().header(t).put(0.f).put(0.f).put(pedals[i]));
  }
  if (spec.with_brake) {
    Write(bag, "/vehicle/brake_report", kT0 + 60000000, "dbw_mkz_msgs/BrakeReport", kBrakeDef,
          Bytes().header(kT0 + 60000000).put(0.f).put(0.f).put<uint8_t>(0).put(0.f).put(0.2f).put<uint8_t>(1));
  }
  bag.close();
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
    BagSpec spec;
    spec.compression = compression;
    const std::string bag = MakeBag(absl::StrCat("ok_", compression), spec);
    bag_sizes.push_back(ReadFile(bag)->size());
    const std::string out = TempDir(absl::StrCat("bag_out_", compression));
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
    BagSpec spec;
    spec.with_brake = false;
    const absl::Status st = Import(MakeBag("no_brake", spec), TempDir("e1"), &stats);
    EXPECT_THAT(std::string(st.message()), HasSubstr("no_brake.bag: missing topic /vehicle/brake_report; the bag has: "));
  }
  {
    BagSpec spec;
    spec.out_of_order = true;
    const absl::Status st = Import(MakeBag("disorder", spec), TempDir("e2"), &stats);
    EXPECT_THAT(std::string(st.message()),
                HasSubstr(absl::StrCat("/center_camera/image_color/compressed: out-of-order stamps: image 2 has stamp ",
                                       kT0 + 50000000, " ns")));
  }
  {
    BagSpec spec;
    spec.junk_image = true;
    const absl::Status st = Import(MakeBag("junk", spec), TempDir("e3"), &stats);
    EXPECT_THAT(std::string(st.message()),
                HasSubstr(absl::StrCat("/center_camera/image_color/compressed stamp ", kT0 + 100000000,
                                       ": undecodable image: cv::imdecode failed on 4 bytes of format \"png\"")));
  }
  EXPECT_THAT(std::string(Import(TempDir("nonexistent.bag"), TempDir("e4"), &stats).message()),
              HasSubstr("cannot open bag"));
}

}  // namespace
}  // namespace carnet::data
