// Writes small Udacity-style rosbags for tests and the bag fuzz target: any
// datatype with its definition text, serialized by hand, so a test can write
// the differing dbw_mkz_msgs / sensor_msgs versions without their packages.
#ifndef CARNET_DATA_UDACITY_BAG_TESTING_H_
#define CARNET_DATA_UDACITY_BAG_TESTING_H_

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace carnet::data::testing {

// Little-endian ROS1 serialization.
struct RosBytes {
  std::vector<uint8_t> b;
  template <typename T>
  RosBytes& put(T v) {
    const size_t n = b.size();
    b.resize(n + sizeof(T));
    std::memcpy(b.data() + n, &v, sizeof(T));
    return *this;
  }
  RosBytes& str(const std::string& s);
  RosBytes& blob(const std::vector<uint8_t>& d);
  RosBytes& header(int64_t stamp_ns);  // std_msgs/Header, frame "f"
};

inline constexpr int64_t kBagT0 = 1479424215000000000;  // stamps: kBagT0 + offsets in ns

struct TestBagSpec {
  uint32_t compression = 0;  // rosbag::compression::CompressionType
  bool with_brake = true;
  bool out_of_order = false;  // the third center stamp goes back in time
  bool junk_image = false;    // the second center image does not decode
};

// Center: PNGs of gray 40, 80, 120 (8x6) at +0, +100, +200 ms (compressed);
// left: raw rgb8 images at +90 ms (R=200,G=100,B=0) and +210 ms (R=100);
// steering (1.48, -2.96, 0 rad; speed 5, 6, 7) at +0, +120, +190 ms;
// throttle (0.154, 0.155, 0.3) at +10, +110, +205; brake 0.2 at +60.
// An older and a newer report layout (the newer adds fields before
// pedal_output). Returns false if the bag cannot be written.
bool WriteTestBag(const std::string& path, const TestBagSpec& spec);

}  // namespace carnet::data::testing

#endif  // CARNET_DATA_UDACITY_BAG_TESTING_H_
