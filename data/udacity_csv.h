// Imports one extracted Udacity recording (SPEC 2.3) as one log. Two forms
// of a directory are read:
//
// 1. `rostopic echo -p` form: camera images named by their stamp in ns
//    (center/1479424215880976321.jpg, also left/, right/; .jpg/.jpeg/.png)
//    and the CSVs steering_report.csv (%time, field.steering_wheel_angle,
//    field.speed), throttle_report.csv and brake_report.csv (%time,
//    field.pedal_output). %time is in ns.
// 2. interpolated.csv form (index, timestamp, width, height, frame_id,
//    filename, angle, torque, speed, ...): frames are the rows whose frame_id
//    is center_camera (left_camera, right_camera), filename relative to the
//    directory; steering angle and speed come from its rows. It has no
//    pedals, so throttle_report.csv and brake_report.csv are read beside it
//    when present; otherwise the import fails unless missing_pedals_as_zero.
//
// Chosen when interpolated.csv exists. Camera "center" is stored as
// "front" (the reference), "left" and "right" keep their names.
#ifndef CARNET_DATA_UDACITY_CSV_H_
#define CARNET_DATA_UDACITY_CSV_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "data/dataset_writer.h"
#include "data/udacity_common.h"

namespace carnet::data {

struct UdacityCsvOptions {
  std::vector<std::string> cameras = {"center"};  // center first; left/right optional
  int size = 256;
  bool missing_pedals_as_zero = false;  // interpolated.csv without pedal CSVs
};

// Dataset camera names for the options' cameras ("center" -> "front").
std::vector<std::string> UdacityCameraNames(const std::vector<std::string>& udacity_cameras);

absl::Status ImportUdacityCsv(const std::string& dir, const std::string& log_name, const UdacityCsvOptions& options,
                              DatasetWriter& writer, ImportStats* stats);

}  // namespace carnet::data

#endif  // CARNET_DATA_UDACITY_CSV_H_
