#include "data/udacity_bag_testing.h"

#include <exception>

#include "opencv2/imgcodecs.hpp"
#include "rosbag/bag.h"

namespace carnet::data::testing {
namespace {

// A message that is already serialized: the bag stores its datatype and
// definition per connection, which is all the importer reads.
struct RawMessage {
  std::string datatype, definition;
  std::vector<uint8_t> bytes;
};

}  // namespace
}  // namespace carnet::data::testing

namespace ros {
namespace message_traits {
using carnet::data::testing::RawMessage;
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
struct Serializer<carnet::data::testing::RawMessage> {
  template <typename Stream>
  static void write(Stream& s, const carnet::data::testing::RawMessage& m) {
    std::memcpy(s.advance(static_cast<uint32_t>(m.bytes.size())), m.bytes.data(), m.bytes.size());
  }
  static uint32_t serializedLength(const carnet::data::testing::RawMessage& m) {
    return static_cast<uint32_t>(m.bytes.size());
  }
};
}  // namespace serialization
}  // namespace ros

namespace carnet::data::testing {
namespace {

const std::string kHeader =
    "================================================================================\n"
    "MSG: std_msgs/Header\nuint32 seq\ntime stamp\nstring frame_id\n";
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

void Write(rosbag::Bag& bag, const std::string& topic, int64_t t, const std::string& type, const std::string& def,
           const RosBytes& bytes) {
  RawMessage m{type, def, bytes.b};
  ros::Time time;
  time.fromNSec(static_cast<uint64_t>(t));
  bag.write(topic, time, m);
}

}  // namespace

RosBytes& RosBytes::str(const std::string& s) {
  put<uint32_t>(static_cast<uint32_t>(s.size()));
  b.insert(b.end(), s.begin(), s.end());
  return *this;
}

RosBytes& RosBytes::blob(const std::vector<uint8_t>& d) {
  put<uint32_t>(static_cast<uint32_t>(d.size()));
  b.insert(b.end(), d.begin(), d.end());
  return *this;
}

RosBytes& RosBytes::header(int64_t stamp_ns) {
  return put<uint32_t>(0)
      .put<uint32_t>(static_cast<uint32_t>(stamp_ns / 1000000000))
      .put<uint32_t>(static_cast<uint32_t>(stamp_ns % 1000000000))
      .str("f");
}

bool WriteTestBag(const std::string& path, const TestBagSpec& spec) {
  try {
    rosbag::Bag bag;
    bag.open(path, rosbag::bagmode::Write);
    bag.setCompression(static_cast<rosbag::compression::CompressionType>(spec.compression));
    const int64_t center[3] = {0, 100000000, spec.out_of_order ? 50000000 : 200000000};
    for (int i = 0; i < 3; ++i) {
      std::vector<uint8_t> png;
      const int v = 40 * (i + 1);
      cv::imencode(".png", cv::Mat(6, 8, CV_8UC3, cv::Scalar(v, v, v)), png);
      if (spec.junk_image && i == 1) png = {1, 2, 3, 4};
      // Bag (receive) times always increase; header stamps may not.
      Write(bag, "/center_camera/image_color/compressed", kBagT0 + i * 100000000 + 1000,
            "sensor_msgs/CompressedImage", kCompressedDef, RosBytes().header(kBagT0 + center[i]).str("png").blob(png));
    }
    for (int i = 0; i < 2; ++i) {
      std::vector<uint8_t> rgb(6 * 8 * 3);
      for (size_t p = 0; p < rgb.size(); p += 3) {
        rgb[p] = static_cast<uint8_t>(200 - 100 * i);
        rgb[p + 1] = 100;
        rgb[p + 2] = 0;
      }
      const int64_t t = kBagT0 + 90000000 + i * 120000000;
      Write(bag, "/left_camera/image_color", t, "sensor_msgs/Image", kImageDef,
            RosBytes().header(t).put<uint32_t>(6).put<uint32_t>(8).str("rgb8").put<uint8_t>(0).put<uint32_t>(24).blob(
                rgb));
    }
    const float angles[3] = {1.48f, -2.96f, 0.0f};
    const int64_t steering_t[3] = {0, 120000000, 190000000};
    for (int i = 0; i < 3; ++i) {
      const int64_t t = kBagT0 + steering_t[i];
      Write(bag, "/vehicle/steering_report", t, "dbw_mkz_msgs/SteeringReport", kSteeringDef,
            RosBytes().header(t).put(angles[i]).put(0.f).put(0.f).put(5.0f + i).put<uint8_t>(1));
    }
    const float pedals[3] = {0.154f, 0.155f, 0.3f};
    const int64_t throttle_t[3] = {10000000, 110000000, 205000000};
    for (int i = 0; i < 3; ++i) {
      const int64_t t = kBagT0 + throttle_t[i];
      Write(bag, "/vehicle/throttle_report", t, "dbw_mkz_msgs/ThrottleReport", kThrottleDef,
            RosBytes().header(t).put(0.f).put(0.f).put(pedals[i]));
    }
    if (spec.with_brake) {
      Write(bag, "/vehicle/brake_report", kBagT0 + 60000000, "dbw_mkz_msgs/BrakeReport", kBrakeDef,
            RosBytes().header(kBagT0 + 60000000).put(0.f).put(0.f).put<uint8_t>(0).put(0.f).put(0.2f).put<uint8_t>(1));
    }
    bag.close();
  } catch (const std::exception&) {
    return false;
  }
  return true;
}

}  // namespace carnet::data::testing
