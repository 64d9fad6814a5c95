#include "data/udacity_bag.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "core/status_macros.h"
#include "data/ros_message.h"
#include "opencv2/imgcodecs.hpp"
#include "opencv2/imgproc.hpp"
#include "ros/serialization.h"
#include "rosbag/bag.h"
#include "rosbag/view.h"

namespace carnet::data {
namespace {

// One message's serialized bytes.
std::vector<uint8_t> RawBytes(const rosbag::MessageInstance& m) {
  std::vector<uint8_t> buf(m.size());
  ros::serialization::OStream s(buf.data(), static_cast<uint32_t>(buf.size()));
  m.write(s);
  return buf;
}

absl::StatusOr<const RosValue*> GetField(const RosFields& fields, const std::string& name, const std::string& topic,
                                         const std::string& datatype) {
  auto it = fields.find(name);
  if (it == fields.end()) {
    std::vector<std::string> names;
    for (const auto& [n, unused] : fields) names.push_back(n);
    return absl::InvalidArgumentError(absl::StrCat("topic ", topic, " (", datatype, "): no field \"", name,
                                                   "\" in its message definition; fields: ", absl::StrJoin(names, ", ")));
  }
  return &it->second;
}

// A sensor_msgs/Image or CompressedImage as an OpenCV image.
absl::StatusOr<cv::Mat> DecodeImage(const RosFields& f, const std::string& topic, const std::string& datatype) {
  ASSIGN_OR_RETURN(const RosValue* data, GetField(f, "data", topic, datatype));
  if (f.count("format") > 0) {  // CompressedImage
    const cv::Mat buf(1, static_cast<int>(data->size), CV_8UC1, const_cast<uint8_t*>(data->bytes));
    cv::Mat img = cv::imdecode(buf, cv::IMREAD_COLOR);
    if (img.empty()) {
      return absl::InvalidArgumentError(
          absl::StrCat("cv::imdecode failed on ", data->size, " bytes of format \"", f.at("format").text, "\""));
    }
    return img;
  }
  ASSIGN_OR_RETURN(const RosValue* height, GetField(f, "height", topic, datatype));
  ASSIGN_OR_RETURN(const RosValue* width, GetField(f, "width", topic, datatype));
  ASSIGN_OR_RETURN(const RosValue* step, GetField(f, "step", topic, datatype));
  ASSIGN_OR_RETURN(const RosValue* encoding, GetField(f, "encoding", topic, datatype));
  const int h = static_cast<int>(height->number), w = static_cast<int>(width->number);
  const size_t row = static_cast<size_t>(step->number);
  static const std::map<std::string, std::pair<int, int>> kinds = {
      // encoding -> (channels, cvtColor code to BGR, or -1 for none)
      {"mono8", {1, -1}},
      {"8UC1", {1, -1}},
      {"bgr8", {3, -1}},
      {"8UC3", {3, -1}},
      {"rgb8", {3, cv::COLOR_RGB2BGR}},
      {"bgra8", {4, cv::COLOR_BGRA2BGR}},
      {"rgba8", {4, cv::COLOR_RGBA2BGR}},
      // ROS names Bayer patterns by their first row; OpenCV by the second.
      {"bayer_rggb8", {1, cv::COLOR_BayerBG2BGR}},
      {"bayer_bggr8", {1, cv::COLOR_BayerRG2BGR}},
      {"bayer_gbrg8", {1, cv::COLOR_BayerGR2BGR}},
      {"bayer_grbg8", {1, cv::COLOR_BayerGB2BGR}},
  };
  auto kind = kinds.find(encoding->text);
  if (kind == kinds.end()) {
    return absl::InvalidArgumentError(absl::StrCat("unsupported image encoding \"", encoding->text, "\""));
  }
  const int channels = kind->second.first;
  if (h <= 0 || w <= 0 || row < static_cast<size_t>(w) * channels || data->size < row * h) {
    return absl::InvalidArgumentError(absl::StrCat("image ", w, "x", h, " ", encoding->text, " with step ", row,
                                                   " does not fit its ", data->size, " data bytes"));
  }
  const cv::Mat view(h, w, CV_8UC(channels), const_cast<uint8_t*>(data->bytes), row);
  cv::Mat out;
  if (kind->second.second >= 0) {
    cv::cvtColor(view, out, kind->second.second);
  } else {
    out = view.clone();
  }
  return out;
}

// rosbag_storage allocates whatever a record's length fields claim (4 GB
// for a corrupt header length; slow, and under AddressSanitizer very slow),
// so the top-level records are walked first: every header and data length
// must fit in the file, every header field in its header, and a compressed
// chunk may claim at most kMaxChunkBytes. Uncompressed chunks are walked
// inside too. (Records inside compressed chunks are left to the child below.)
constexpr uint64_t kMaxChunkBytes = uint64_t{1} << 30;

uint32_t Le32(const char* p) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<uint32_t>(static_cast<uint8_t>(p[i])) << (8 * i);
  return v;
}

// The records in [begin, end) of `in`; `depth` 0 is the file, 1 a chunk.
absl::Status ScanRecords(std::istream& in, uint64_t begin, uint64_t end, const std::string& where, int depth) {
  uint64_t at = begin;
  char word[4];
  while (at < end) {
    const uint64_t record_at = at;
    auto fail = [&](const std::string& what) {
      return absl::DataLossError(absl::StrCat(where, ": corrupt bag: the ", depth == 0 ? "record" : "chunk record",
                                              " at byte ", record_at, " ", what));
    };
    auto read_u32 = [&](uint32_t* v) {
      if (end - at < 4 || !in.seekg(static_cast<std::streamoff>(at)) || !in.read(word, 4)) return false;
      *v = Le32(word);
      at += 4;
      return true;
    };
    uint32_t header_len = 0, data_len = 0;
    if (!read_u32(&header_len)) return fail("is cut short");
    if (header_len > end - at) return fail(absl::StrCat("claims a ", header_len, "-byte header, ", end - at, " remain"));
    std::string header(header_len, '\0');
    if (!in.read(header.data(), header_len)) return fail("has an unreadable header");
    at += header_len;
    std::map<std::string, std::string> fields;
    for (size_t f = 0; f < header.size();) {
      if (header.size() - f < 4) return fail("has a header field cut short");
      const uint32_t field_len = Le32(header.data() + f);
      f += 4;
      if (field_len > header.size() - f) return fail(absl::StrCat("has a ", field_len, "-byte header field"));
      const std::string field = header.substr(f, field_len);
      const size_t eq = field.find('=');
      if (eq == std::string::npos) return fail("has a header field without '='");
      fields[field.substr(0, eq)] = field.substr(eq + 1);
      f += field_len;
    }
    if (!read_u32(&data_len)) return fail("has no data length");
    if (data_len > end - at) return fail(absl::StrCat("claims ", data_len, " bytes of data, ", end - at, " remain"));
    const auto op = fields.find("op");
    if (depth == 0 && op != fields.end() && op->second == std::string(1, '\x05')) {  // a chunk
      const auto size = fields.find("size");
      if (size == fields.end() || size->second.size() != 4) return fail("is a chunk without a 4-byte size");
      const uint32_t claimed = Le32(size->second.data());
      if (claimed > kMaxChunkBytes) return fail(absl::StrCat("is a chunk claiming ", claimed, " bytes"));
      const auto compression = fields.find("compression");
      if (compression != fields.end() && compression->second == "none") {
        if (claimed != data_len) {
          return fail(absl::StrCat("is an uncompressed chunk of ", data_len, " bytes claiming ", claimed));
        }
        RETURN_IF_ERROR(ScanRecords(in, at, at + data_len, where, depth + 1));
      }
    }
    at += data_len;
  }
  return absl::OkStatus();
}

absl::Status ScanBag(const std::string& bag_path) {
  std::ifstream in(bag_path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat("cannot open bag ", bag_path));
  in.seekg(0, std::ios::end);
  const uint64_t size = static_cast<uint64_t>(in.tellg());
  constexpr char kVersion[] = "#ROSBAG V2.0\n";
  const size_t version_len = sizeof(kVersion) - 1;
  std::string version(version_len, '\0');
  in.seekg(0);
  if (!in.read(version.data(), version_len) || version != kVersion) {
    return absl::DataLossError(absl::StrCat(bag_path, ": not a version 2.0 rosbag (no \"#ROSBAG V2.0\" line)"));
  }
  return ScanRecords(in, version_len, size, bag_path, 0);
}

// Debian's rosbag_storage trusts the offsets and lengths inside a bag: a
// corrupt index position, index or chunk makes it read out of bounds and
// crash, even in Bag::open (found by //data:udacity_bag_fuzz). So a child
// process first opens the bag and reads every message once; a child that dies means a corrupt bag, reported as an error naming
// it, where the importer itself would have crashed. rosbag's reading is
// deterministic, so what the child read the importer reads too.
absl::Status ReadThroughInChild(const std::string& bag_path) {
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) return absl::InternalError(absl::StrCat("fork failed before reading ", bag_path));
  if (pid == 0) {
    int code = 0;
    try {
      rosbag::Bag bag;
      bag.open(bag_path, rosbag::bagmode::Read);
      rosbag::View all(bag);
      for (const rosbag::MessageInstance& m : all) (void)RawBytes(m);
    } catch (...) {
      code = 3;  // an exception: the importer reports it itself
    }
    ::_exit(code);  // no atexit handlers, no flushing of the parent's buffers
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return absl::InternalError(absl::StrCat("waitpid failed reading ", bag_path));
  }
  if (WIFEXITED(status) && (WEXITSTATUS(status) == 0 || WEXITSTATUS(status) == 3)) return absl::OkStatus();
  return absl::DataLossError(absl::StrCat(
      bag_path, ": corrupt bag: rosbag_storage ",
      WIFSIGNALED(status) ? absl::StrCat("crashed (signal ", WTERMSIG(status), ")")
                          : absl::StrCat("failed (exit status ", WEXITSTATUS(status), ")"),
      " reading its chunks and index"));
}

int64_t Stamp(const RosFields& f, const rosbag::MessageInstance& m) {
  auto it = f.find("header.stamp");
  if (it != f.end() && it->second.kind == RosValue::kTime && it->second.time_ns != 0) return it->second.time_ns;
  return static_cast<int64_t>(m.getTime().toNSec());
}

}  // namespace

absl::Status ImportUdacityBag(const std::string& bag_path, const std::string& log_name,
                              const UdacityBagOptions& options, DatasetWriter& writer, ImportStats* stats) {
  if (options.cameras.empty() || options.cameras[0] != "center") {
    return absl::InvalidArgumentError("udacity bag: the first camera must be \"center\" (the reference)");
  }
  RETURN_IF_ERROR(ScanBag(bag_path));
  // Before this process opens it: opening reads the index, which a corrupt
  // index_pos makes rosbag_storage read out of bounds.
  RETURN_IF_ERROR(ReadThroughInChild(bag_path));
  rosbag::Bag bag;
  try {
    bag.open(bag_path, rosbag::bagmode::Read);
  } catch (const std::exception& e) {
    return absl::NotFoundError(absl::StrCat("cannot open bag ", bag_path, ": ", e.what()));
  }
  try {
    rosbag::View all(bag);
    std::set<std::string> topics;
    // One decoder per connection: each carries its own definition. Keyed by
    // the address of the connection's definition string, which every
    // MessageInstance of that connection returns.
    std::map<const std::string*, std::unique_ptr<RosMessageDecoder>> decoders;
    for (const rosbag::ConnectionInfo* c : all.getConnections()) {
      topics.insert(c->topic);
      auto d = RosMessageDecoder::Create(c->datatype, c->msg_def);
      if (!d.ok()) {
        return absl::InvalidArgumentError(absl::StrCat(bag_path, " topic ", c->topic, ": ", d.status().message()));
      }
      decoders[&c->msg_def] = std::make_unique<RosMessageDecoder>(*std::move(d));
    }
    auto decoder_for = [&](const rosbag::MessageInstance& m) -> absl::StatusOr<const RosMessageDecoder*> {
      auto it = decoders.find(&m.getMessageDefinition());
      if (it != decoders.end()) return it->second.get();
      ASSIGN_OR_RETURN(RosMessageDecoder d, RosMessageDecoder::Create(m.getDataType(), m.getMessageDefinition()));
      auto& slot = decoders[&m.getMessageDefinition()];
      slot = std::make_unique<RosMessageDecoder>(std::move(d));
      return slot.get();
    };
    auto missing = [&](const std::string& topic) {
      return absl::FailedPreconditionError(absl::StrCat(bag_path, ": missing topic ", topic,
                                                        "; the bag has: ", absl::StrJoin(topics, ", ")));
    };
    std::vector<std::string> camera_topics;
    for (const std::string& c : options.cameras) {
      const std::string raw = absl::StrCat("/", c, "_camera/image_color");
      const std::string compressed = raw + "/compressed";
      if (topics.count(compressed) > 0) {
        camera_topics.push_back(compressed);
      } else if (topics.count(raw) > 0) {
        camera_topics.push_back(raw);
      } else {
        return missing(absl::StrCat(compressed, " (or ", raw, ")"));
      }
    }
    const std::string steering = "/vehicle/steering_report", throttle = "/vehicle/throttle_report",
                      brake = "/vehicle/brake_report";
    for (const std::string* t : {&steering, &throttle, &brake}) {
      if (topics.count(*t) == 0) return missing(*t);
    }

    UdacitySensors sensors;
    sensors.steering_wheel_angle.topic = steering + " steering_wheel_angle";
    sensors.speed.topic = steering + " speed";
    sensors.throttle_pedal.topic = throttle + " pedal_output";
    sensors.brake_pedal.topic = brake + " pedal_output";
    struct Frames {
      std::vector<int64_t> stamps;
      std::vector<rosbag::MessageInstance> messages;
    };
    std::map<std::string, Frames> frames;
    auto push = [](TimeSeries& s, int64_t t, const RosValue* v) {
      s.stamps_ns.push_back(t);
      s.values.push_back(v->number);
    };
    std::vector<std::string> wanted = camera_topics;
    wanted.insert(wanted.end(), {steering, throttle, brake});
    rosbag::View view(bag, rosbag::TopicQuery(wanted));
    for (const rosbag::MessageInstance& m : view) {
      const std::string& topic = m.getTopic();
      const bool is_camera = std::find(camera_topics.begin(), camera_topics.end(), topic) != camera_topics.end();
      ASSIGN_OR_RETURN(const RosMessageDecoder* decoder, decoder_for(m));
      const std::vector<uint8_t> bytes = RawBytes(m);
      absl::StatusOr<RosFields> f = decoder->Decode(bytes.data(), bytes.size());
      if (!f.ok()) {
        return absl::DataLossError(absl::StrCat(bag_path, " topic ", topic, " at bag time ", m.getTime().toNSec(),
                                                ": ", f.status().message()));
      }
      const int64_t t = Stamp(*f, m);
      if (is_camera) {
        frames[topic].stamps.push_back(t);
        frames[topic].messages.push_back(m);
      } else if (topic == steering) {
        ASSIGN_OR_RETURN(const RosValue* angle, GetField(*f, "steering_wheel_angle", topic, m.getDataType()));
        ASSIGN_OR_RETURN(const RosValue* speed, GetField(*f, "speed", topic, m.getDataType()));
        push(sensors.steering_wheel_angle, t, angle);
        push(sensors.speed, t, speed);
      } else {
        ASSIGN_OR_RETURN(const RosValue* pedal, GetField(*f, "pedal_output", topic, m.getDataType()));
        push(topic == throttle ? sensors.throttle_pedal : sensors.brake_pedal, t, pedal);
      }
    }

    const std::vector<std::string> names = [&] {
      std::vector<std::string> n;
      for (const auto& c : options.cameras) n.push_back(c == "center" ? "front" : c);
      return n;
    }();
    std::vector<CameraStream> cameras;
    for (size_t c = 0; c < camera_topics.size(); ++c) {
      const std::string topic = camera_topics[c];
      Frames& fr = frames[topic];
      CameraStream cam;
      cam.name = names[c];
      cam.topic = topic;
      cam.stamps_ns = fr.stamps;
      const std::vector<rosbag::MessageInstance>* messages = &fr.messages;
      cam.decode = [messages, &decoder_for, topic](size_t i) -> absl::StatusOr<cv::Mat> {
        const rosbag::MessageInstance& m = (*messages)[i];
        const std::vector<uint8_t> bytes = RawBytes(m);
        ASSIGN_OR_RETURN(const RosMessageDecoder* decoder, decoder_for(m));
        ASSIGN_OR_RETURN(const RosFields f, decoder->Decode(bytes.data(), bytes.size()));
        return DecodeImage(f, topic, m.getDataType());
      };
      cameras.push_back(std::move(cam));
    }
    return WriteUdacityLog(writer, log_name, cameras, sensors, options.size, stats);
  } catch (const std::exception& e) {
    return absl::DataLossError(absl::StrCat("reading bag ", bag_path, ": ", e.what()));
  }
}

}  // namespace carnet::data
