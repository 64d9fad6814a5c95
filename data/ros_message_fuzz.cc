// Fuzz target: the definition-driven ROS1 message decoder (data/ros_message.h)
// on a mutated definition and message. Input members: "datatype",
// "definition" (text), "message" (bytes).
#include "core/fuzz_target.h"
#include "data/ros_message.h"
#include "data/udacity_bag_testing.h"

namespace carnet::data {
namespace {

const char kHeader[] =
    "================================================================================\n"
    "MSG: std_msgs/Header\nuint32 seq\ntime stamp\nstring frame_id\n";

std::string Str(const testing::RosBytes& b) { return std::string(b.b.begin(), b.b.end()); }

std::vector<fuzz::Bundle> Seeds() {
  using testing::RosBytes;
  std::vector<fuzz::Bundle> seeds;
  // A report with constants, a fixed array, a string array and a nested
  // type holding an array of headers: every construct the decoder knows.
  seeds.push_back({{"datatype", "dbw_mkz_msgs/SteeringReport"},
                   {"definition", std::string("uint8 CMD_ANGLE=0\nstring NAME=a # comment\nHeader header\n"
                                              "float32 steering_wheel_angle\nfloat64[2] pad\nstring[] notes\n"
                                              "duration age\nint64 count\nbool enabled\nchar c\nbyte b\n"
                                              "dbw_mkz_msgs/Extra extra\n"
                                              "================================================================================\n"
                                              "MSG: dbw_mkz_msgs/Extra\nHeader[] stamps\nint16 code\nint8[3] raw\n") +
                                      kHeader},
                   {"message", Str(RosBytes()
                                       .header(testing::kBagT0)
                                       .put(0.5f)
                                       .put(1.0)
                                       .put(2.0)
                                       .put<uint32_t>(2)
                                       .str("a")
                                       .str("bc")
                                       .put<int32_t>(3)
                                       .put<int32_t>(4)
                                       .put<int64_t>(-5)
                                       .put<uint8_t>(1)
                                       .put<uint8_t>('x')
                                       .put<uint8_t>(7)
                                       .put<uint32_t>(1)
                                       .header(testing::kBagT0 + 1)
                                       .put<int16_t>(-3)
                                       .put<int8_t>(1)
                                       .put<int8_t>(2)
                                       .put<int8_t>(3))}});
  // A raw image: uint8[] data comes back as a byte range.
  std::vector<uint8_t> pixels(2 * 3 * 3, 9);
  seeds.push_back({{"datatype", "sensor_msgs/Image"},
                   {"definition", std::string("Header header\nuint32 height\nuint32 width\nstring encoding\n"
                                              "uint8 is_bigendian\nuint32 step\nuint8[] data\n") +
                                      kHeader},
                   {"message", Str(RosBytes()
                                       .header(testing::kBagT0)
                                       .put<uint32_t>(2)
                                       .put<uint32_t>(3)
                                       .str("rgb8")
                                       .put<uint8_t>(0)
                                       .put<uint32_t>(9)
                                       .blob(pixels))}});
  return seeds;
}

absl::Status Run(const fuzz::Bundle& input) {
  auto member = [&](const char* name) { return input.count(name) ? input.at(name) : std::string(); };
  absl::StatusOr<RosMessageDecoder> decoder = RosMessageDecoder::Create(member("datatype"), member("definition"));
  if (!decoder.ok()) return decoder.status();
  const std::string message = member("message");
  // A copy of exactly the message's size, so reading one byte past it is an
  // AddressSanitizer report, not a read of the string's terminator.
  std::vector<uint8_t> bytes(message.begin(), message.end());
  absl::StatusOr<RosFields> fields = decoder->Decode(bytes.data(), bytes.size());
  if (!fields.ok()) return fields.status();
  for (const auto& [name, value] : *fields) {
    if (value.kind == RosValue::kBytes && value.size > 0) {
      // The range must lie inside the message.
      if (value.bytes < bytes.data() || value.bytes + value.size > bytes.data() + bytes.size()) {
        return fuzz::InvariantViolation(name + ": a byte range outside the message");
      }
    }
  }
  return absl::OkStatus();
}

}  // namespace
}  // namespace carnet::data

carnet::fuzz::Target MakeTarget() {
  return {[](const carnet::fuzz::Bundle& input, const std::string&) { return carnet::data::Run(input); },
          [](const std::string&) -> absl::StatusOr<std::vector<carnet::fuzz::Bundle>> {
            return carnet::data::Seeds();
          }};
}

CARNET_FUZZ_TARGET(MakeTarget)
