// Imports one Udacity rosbag (SPEC 2.3) as one log, reading it with
// Debian's rosbag_storage (uncompressed, bz2 and lz4 chunks) and decoding
// every message with the definition its connection record carries
// (data/ros_message.h), so the differing versions of dbw_mkz_msgs and
// sensor_msgs decode without compiled-in layouts.
//
// Topics: camera c ("center", "left", "right") is /<c>_camera/image_color/
// compressed (sensor_msgs/CompressedImage) if the bag has it, else
// /<c>_camera/image_color (sensor_msgs/Image: mono8, rgb8, bgr8, rgba8,
// bgra8 and bayer_{rggb,bggr,gbrg,grbg}8); /vehicle/steering_report
// (steering_wheel_angle, speed), /vehicle/throttle_report and
// /vehicle/brake_report (pedal_output). Stamps are header.stamp (the bag's
// receive time for a message without a header or with a zero stamp).
#ifndef CARNET_DATA_UDACITY_BAG_H_
#define CARNET_DATA_UDACITY_BAG_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "data/dataset_writer.h"
#include "data/udacity_common.h"

namespace carnet::data {

struct UdacityBagOptions {
  std::vector<std::string> cameras = {"center"};  // center first
  int size = 256;
};

absl::Status ImportUdacityBag(const std::string& bag_path, const std::string& log_name,
                              const UdacityBagOptions& options, DatasetWriter& writer, ImportStats* stats);

}  // namespace carnet::data

#endif  // CARNET_DATA_UDACITY_BAG_H_
