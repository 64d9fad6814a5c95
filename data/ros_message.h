// Decodes ROS1 serialized messages using the message definition text that a
// bag stores with each connection (the "message_definition" field: the main
// type's fields, then "MSG: pkg/Type" sections for every nested type). No
// layout is compiled in, so any version of dbw_mkz_msgs/SteeringReport or
// sensor_msgs/Image decodes as long as its bag carries its definition.
//
// Decode() walks the whole message and returns every scalar field by dotted
// path ("header.stamp", "steering_wheel_angle", "pedal_output"); uint8[] /
// int8[] / char[] fields come back as byte ranges into the message (e.g.
// "data" of an image). Other arrays are skipped over correctly but not
// returned.
#ifndef CARNET_DATA_ROS_MESSAGE_H_
#define CARNET_DATA_ROS_MESSAGE_H_

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace carnet::data {

struct RosValue {
  enum Kind { kNumber, kTime, kString, kBytes } kind = kNumber;
  double number = 0;  // every numeric type (and bool)
  int64_t time_ns = 0;  // time and duration: sec * 1e9 + nsec
  std::string text;
  const uint8_t* bytes = nullptr;
  size_t size = 0;
};

using RosFields = std::map<std::string, RosValue>;

class RosMessageDecoder {
 public:
  // `datatype` like "dbw_mkz_msgs/SteeringReport"; `definition` as stored in
  // the bag. InvalidArgument naming the type and line when it does not parse.
  static absl::StatusOr<RosMessageDecoder> Create(const std::string& datatype, const std::string& definition);

  // DataLoss naming the field when the bytes end early or are left over.
  absl::StatusOr<RosFields> Decode(const uint8_t* data, size_t size) const;

  const std::string& datatype() const { return datatype_; }

 private:
  struct Field {
    std::string type;   // primitive name or resolved "pkg/Type"
    std::string name;
    bool array = false;
    int fixed_length = -1;  // T[N]
  };
  using Types = std::map<std::string, std::vector<Field>>;
  absl::Status DecodeType(const std::string& type, const std::string& prefix, const uint8_t*& p, const uint8_t* end,
                          RosFields* out, bool keep) const;

  std::string datatype_;
  std::shared_ptr<const Types> types_;
};

}  // namespace carnet::data

#endif  // CARNET_DATA_ROS_MESSAGE_H_
