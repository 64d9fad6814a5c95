#include "data/ros_message.h"

#include <cstring>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace carnet::data {
namespace {

// Little-endian ROS1 serialization of hand-written messages.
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
  Bytes& header(uint32_t seq, uint32_t sec, uint32_t nsec, const std::string& frame) {
    return put(seq).put(sec).put(nsec).str(frame);
  }
};

const char kHeaderDef[] =
    "================================================================================\n"
    "MSG: std_msgs/Header\n"
    "uint32 seq\ntime stamp\nstring frame_id\n";

// Two versions of the same report: the newer one inserts fields (and an
// array) before speed, so a fixed layout would read the wrong bytes.
const std::string kSteeringV1 = std::string(
    "Header header\n"
    "float32 steering_wheel_angle  # rad\n"
    "float32 steering_wheel_angle_cmd\n"
    "float32 steering_wheel_torque\n"
    "float32 speed\n"
    "bool enabled\n") + kHeaderDef;
const std::string kSteeringV2 = std::string(
    "uint8 CMD_ANGLE=0\n"
    "Header header\n"
    "float32 steering_wheel_angle\n"
    "float32 steering_wheel_cmd\n"
    "uint8 steering_wheel_cmd_type\n"
    "float32 steering_wheel_torque\n"
    "float32[2] pad\n"
    "string[] notes\n"
    "float32 speed\n"
    "bool enabled\n"
    "dbw_mkz_msgs/Extra extra\n"
    "================================================================================\n"
    "MSG: dbw_mkz_msgs/Extra\n"
    "Header[] stamps\n"
    "int16 code\n") + kHeaderDef;

TEST(RosMessageTest, DecodesTwoVersionsFromTheirDefinitions) {
  auto v1 = RosMessageDecoder::Create("dbw_mkz_msgs/SteeringReport", kSteeringV1);
  ASSERT_TRUE(v1.ok()) << v1.status();
  Bytes m1;
  m1.header(7, 1479424215, 880976321, "base").put(0.5f).put(0.0f).put(1.0f).put(12.5f).put<uint8_t>(1);
  auto f1 = v1->Decode(m1.b.data(), m1.b.size());
  ASSERT_TRUE(f1.ok()) << f1.status();
  EXPECT_EQ(f1->at("header.stamp").time_ns, 1479424215880976321);
  EXPECT_EQ(f1->at("header.frame_id").text, "base");
  EXPECT_EQ(f1->at("steering_wheel_angle").number, 0.5);
  EXPECT_EQ(f1->at("speed").number, 12.5);

  auto v2 = RosMessageDecoder::Create("dbw_mkz_msgs/SteeringReport", kSteeringV2);
  ASSERT_TRUE(v2.ok()) << v2.status();
  Bytes m2;
  m2.header(1, 10, 5, "").put(-0.25f).put(0.0f).put<uint8_t>(0).put(2.0f).put(9.0f).put(9.0f);
  m2.put<uint32_t>(2).str("a").str("bc");  // notes
  m2.put(3.5f).put<uint8_t>(0);
  m2.put<uint32_t>(1).header(2, 11, 0, "x").put<int16_t>(-3);  // extra
  auto f2 = v2->Decode(m2.b.data(), m2.b.size());
  ASSERT_TRUE(f2.ok()) << f2.status();
  EXPECT_EQ(f2->at("steering_wheel_angle").number, -0.25);
  EXPECT_EQ(f2->at("speed").number, 3.5);
  EXPECT_EQ(f2->at("extra.code").number, -3);
  EXPECT_EQ(f2->at("header.stamp").time_ns, 10000000005);
  EXPECT_EQ(f2->count("CMD_ANGLE"), 0u);  // constants are not fields
}

TEST(RosMessageTest, ByteArraysComeBackAsRanges) {
  auto d = RosMessageDecoder::Create("sensor_msgs/CompressedImage",
                                     std::string("Header header\nstring format\nuint8[] data\n") + kHeaderDef);
  ASSERT_TRUE(d.ok());
  Bytes m;
  m.header(0, 1, 2, "cam").str("jpeg").put<uint32_t>(3).put<uint8_t>(9).put<uint8_t>(8).put<uint8_t>(7);
  auto f = d->Decode(m.b.data(), m.b.size());
  ASSERT_TRUE(f.ok());
  EXPECT_EQ(f->at("format").text, "jpeg");
  ASSERT_EQ(f->at("data").size, 3u);
  EXPECT_EQ(f->at("data").bytes[2], 7);
  EXPECT_EQ(f->at("data").bytes, m.b.data() + m.b.size() - 3);
}

TEST(RosMessageTest, ErrorsNameTheField) {
  auto d = RosMessageDecoder::Create("dbw_mkz_msgs/SteeringReport", kSteeringV1);
  Bytes m;
  m.header(7, 1, 2, "base").put(0.5f);
  EXPECT_EQ(d->Decode(m.b.data(), m.b.size()).status().message(),
            "dbw_mkz_msgs/SteeringReport: field steering_wheel_angle_cmd needs 4 bytes, only 0 left");
  m.put(0.f).put(0.f).put(0.f).put<uint8_t>(1).put<uint8_t>(1);
  EXPECT_EQ(d->Decode(m.b.data(), m.b.size()).status().message(),
            "dbw_mkz_msgs/SteeringReport: 1 bytes left over after the last field");
  EXPECT_EQ(RosMessageDecoder::Create("a/B", "Foo foo\n").status().message(),
            "message definition of a/B: field foo has type Foo, which the definition does not define");
  EXPECT_FALSE(RosMessageDecoder::Create("a/B", "float32\n").ok());
}

// Definitions that once crashed or hung the decoder (//data:ros_message_fuzz).
TEST(RosMessageTest, MalformedDefinitionsAreRefused) {
  auto message = [](const std::string& datatype, const std::string& def) {
    return std::string(RosMessageDecoder::Create(datatype, def).status().message());
  };
  // A type that contains itself would recurse without end.
  EXPECT_EQ(message("a/B", std::string("Header header\n") + kHeaderDef + "Header inner\n"),
            "message definition of a/B: field inner of std_msgs/Header leads back to std_msgs/Header (a type cannot "
            "contain itself)");
  EXPECT_EQ(message("a/B", "a/C c\n===\nMSG: a/C\na/B b\n"),
            "message definition of a/B: field b of a/C leads back to a/B (a type cannot contain itself)");
  // MSG: renames only a section opened by "===".
  EXPECT_EQ(message("a/B", "MSG: a/C\nint8 x\n"),
            "message definition of a/B line 1: \"MSG: pkg/Type\" must follow a \"===\" line");
  EXPECT_EQ(message("a/B", "a/C c\n===\nMSG: a/C\nint8 x\n===\nMSG: a/C\nint8 y\n"),
            "message definition of a/B: type a/C is defined twice");
  EXPECT_EQ(message("", "int8 x\n"), "message definition: the datatype is empty");
  for (const char* bad : {"int8[ x\n", "int8[-1] x\n", "int8[2 x\n", "[3] x\n", "int8[1][2] x\n"}) {
    EXPECT_THAT(message("a/B", bad), ::testing::HasSubstr("bad array type")) << bad;
  }
}

TEST(RosMessageTest, ArraysOfEmptyTypesTakeNoTime) {
  // 4 billion elements of a type with no bytes: decoded at once, not looped.
  auto d = RosMessageDecoder::Create("a/B", "a/E[] many\nint8 tail\n===\nMSG: a/E\nint8[0] none\n");
  ASSERT_TRUE(d.ok()) << d.status();
  Bytes m;
  m.put<uint32_t>(0xffffffffu).put<int8_t>(5);
  auto f = d->Decode(m.b.data(), m.b.size());
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_EQ(f->at("tail").number, 5);
}

}  // namespace
}  // namespace carnet::data
