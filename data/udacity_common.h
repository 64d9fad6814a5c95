// What the Udacity importers (CSV and rosbag) share: SPEC 2.3's
// preprocessing and the assembly of one log from time-stamped camera frames
// and sensor series.
//
// The front camera's stamps are the reference: step i is front frame i;
// every other camera and every sensor contributes its sample nearest in time
// (the largest such gap per stream is reported). Images become grayscale
// size x size (nearest-neighbour resize). Sensors written, in this order:
//   throttle  QuantizeThrottle(throttle pedal_output)   {0, 0.5, 1}
//   steer     steering_wheel_angle / 14.8               ([-1, 1])
//   brake     QuantizeBrake(brake pedal_output)         {0, 1}
//   speed     SteeringReport.speed                      (m/s)
//   steering_wheel_angle, throttle_pedal, brake_pedal   the raw values
#ifndef CARNET_DATA_UDACITY_COMMON_H_
#define CARNET_DATA_UDACITY_COMMON_H_

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "data/dataset_writer.h"
#include "opencv2/core.hpp"

namespace carnet::data {

inline constexpr double kSteeringRatio = 14.8;  // SPEC 2.3 (Lincoln MKZ)

// SPEC 2.3: bins [0, 0.155, 0.3] -> {0, 0.5, 1}: below 0.155 -> 0, below 0.3
// -> 0.5, otherwise 1.
float QuantizeThrottle(double pedal);
// SPEC 2.3: >= 0.155 -> 1, else 0.
float QuantizeBrake(double pedal);
float NormalizeSteering(double steering_wheel_angle_rad);

// The sensor columns the importers write (see above).
std::vector<std::string> UdacitySensorNames();

// One scalar stream, e.g. /vehicle/throttle_report's pedal_output.
struct TimeSeries {
  std::string topic;  // named in errors
  std::vector<int64_t> stamps_ns;
  std::vector<double> values;

  // FailedPrecondition when empty ("missing topic"), InvalidArgument naming
  // the index and both stamps when a stamp is earlier than the one before.
  absl::Status Validate() const;
  // Index of the sample nearest to `stamp_ns` (the earlier one on a tie).
  size_t Nearest(int64_t stamp_ns) const;
};

struct UdacitySensors {
  TimeSeries steering_wheel_angle, speed, throttle_pedal, brake_pedal;
};

// Frames of one camera in stamp order; decode(i) returns frame i as decoded
// by OpenCV (any size, 1 or 3 channels BGR, or 4 BGRA).
struct CameraStream {
  std::string name;   // dataset camera name: "front", "left", "right"
  std::string topic;  // named in errors (a topic or a directory)
  std::vector<int64_t> stamps_ns;
  std::function<absl::StatusOr<cv::Mat>(size_t index)> decode;
};

struct ImportStats {
  int64_t frames = 0;
  std::map<std::string, int64_t> max_gap_ns;  // per stream, nearest-sample gap to the front stamps
  int64_t first_stamp_ns = 0, last_stamp_ns = 0;
};

// Gray size x size, nearest-neighbour, from a decoded image.
absl::StatusOr<cv::Mat> ToGray(const cv::Mat& decoded, int size);

// Writes one log: cameras[0] is the front (reference) camera. Errors name
// the topic and the stamp (missing topics, out-of-order stamps, images that
// do not decode).
absl::Status WriteUdacityLog(DatasetWriter& writer, const std::string& log_name, const std::vector<CameraStream>& cameras,
                             const UdacitySensors& sensors, int size, ImportStats* stats);

// The schema the importers write: cameras named as given, size x size gray,
// UdacitySensorNames().
DatasetSchema UdacitySchema(const std::vector<std::string>& cameras, int size);

}  // namespace carnet::data

#endif  // CARNET_DATA_UDACITY_COMMON_H_
