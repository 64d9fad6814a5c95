// Fuzz target: the Udacity CSV importer (data/udacity_csv.h), both forms:
// the rostopic CSVs with images named by stamp, and interpolated.csv. Input
// members: the files of one extracted recording (CSVs and PNG/JPEG images,
// which OpenCV decodes).
#include "absl/strings/str_cat.h"
#include "core/fuzz_target.h"
#include "data/dataset_writer.h"
#include "data/udacity_csv.h"
#include "opencv2/imgcodecs.hpp"

namespace carnet::data {
namespace {

absl::Status Run(const fuzz::Bundle& input, const std::string& scratch) {
  if (absl::Status st = fuzz::WriteBundle(input, scratch + "/in"); !st.ok()) return st;
  UdacityCsvOptions options;
  options.size = 4;
  options.cameras = {"center"};
  for (const auto& [name, bytes] : input) {
    if (name.rfind("left/", 0) == 0) options.cameras = {"center", "left"};
  }
  options.missing_pedals_as_zero = input.count("interpolated.csv") > 0 && input.count("throttle_report.csv") == 0;
  absl::StatusOr<std::unique_ptr<DatasetWriter>> writer =
      DatasetWriter::Create(scratch + "/out", UdacitySchema(UdacityCameraNames(options.cameras), options.size),
                            {"udacity_csv", "", 0});
  if (!writer.ok()) return writer.status();
  ImportStats stats;
  if (absl::Status st = ImportUdacityCsv(scratch + "/in", "csv", options, **writer, &stats); !st.ok()) return st;
  return (*writer)->Finish();
}

std::string Encoded(const char* ext, int gray) {
  std::vector<uint8_t> bytes;
  cv::imencode(ext, cv::Mat(8, 12, CV_8UC3, cv::Scalar(gray, gray, gray)), bytes);
  return std::string(bytes.begin(), bytes.end());
}

absl::StatusOr<std::vector<fuzz::Bundle>> Seeds(const std::string&) {
  const std::string report_header = "%time,field.header.seq,field.pedal_input,field.pedal_cmd,field.pedal_output\n";
  fuzz::Bundle rostopic = {
      {"center/1000.png", Encoded(".png", 40)},
      {"center/2000.png", Encoded(".png", 80)},
      {"center/3000.jpg", Encoded(".jpg", 120)},
      {"left/1900.jpg", Encoded(".jpg", 200)},
      {"steering_report.csv",
       "%time,field.header.seq,field.steering_wheel_angle,field.steering_wheel_cmd,field.speed\n"
       "900,1,1.48,0,5.0\n2100,2,-0.74,0,6.0\n3050,3,0.0,0,7.0\n"},
      {"throttle_report.csv", report_header + "1000,1,0,0,0.154\n2000,2,0,0,0.155\n3200,3,0,0,0.3\n"},
      {"brake_report.csv", report_header + "1500,1,0,0,0.155\n2600,2,0,0,0.1\n"},
  };
  fuzz::Bundle interpolated = {
      {"center/10.png", Encoded(".png", 30)},
      {"center/30.png", Encoded(".png", 60)},
      {"interpolated.csv",
       "index,timestamp,width,height,frame_id,filename,angle,torque,speed,lat,long,alt\n"
       "0,10,12,8,center_camera,center/10.png,2.96,0,3.5,0,0,0\n"
       "1,20,12,8,left_camera,left/20.png,0.5,0,3.6,0,0,0\n"
       "2,30,12,8,center_camera,center/30.png,-1.48,0,3.7,0,0,0\n"},
  };
  return std::vector<fuzz::Bundle>{rostopic, interpolated};
}

}  // namespace
}  // namespace carnet::data

carnet::fuzz::Target MakeTarget() { return {carnet::data::Run, carnet::data::Seeds}; }

CARNET_FUZZ_TARGET(MakeTarget)
