#include "data/udacity_common.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "absl/strings/str_cat.h"
#include "core/status_macros.h"
#include "opencv2/imgproc.hpp"

namespace carnet::data {

float QuantizeThrottle(double pedal) {
  if (pedal < 0.155) return 0.0f;
  if (pedal < 0.3) return 0.5f;
  return 1.0f;
}

float QuantizeBrake(double pedal) { return pedal >= 0.155 ? 1.0f : 0.0f; }

float NormalizeSteering(double steering_wheel_angle_rad) {
  return static_cast<float>(steering_wheel_angle_rad / kSteeringRatio);
}

std::vector<std::string> UdacitySensorNames() {
  return {"throttle", "steer", "brake", "speed", "steering_wheel_angle", "throttle_pedal", "brake_pedal"};
}

DatasetSchema UdacitySchema(const std::vector<std::string>& cameras, int size) {
  DatasetSchema s;
  s.width = s.height = size;
  s.cameras = cameras;
  s.sensors = UdacitySensorNames();
  return s;
}

absl::Status TimeSeries::Validate() const {
  if (stamps_ns.empty()) {
    return absl::FailedPreconditionError(absl::StrCat("missing topic ", topic, ": no samples"));
  }
  if (stamps_ns.size() != values.size()) {
    return absl::InternalError(absl::StrCat(topic, ": ", stamps_ns.size(), " stamps but ", values.size(), " values"));
  }
  for (size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      return absl::InvalidArgumentError(
          absl::StrCat(topic, ": sample ", i, " (stamp ", stamps_ns[i], " ns) is ", values[i], ", not finite"));
    }
  }
  for (size_t i = 1; i < stamps_ns.size(); ++i) {
    if (stamps_ns[i] < stamps_ns[i - 1]) {
      return absl::InvalidArgumentError(absl::StrCat(topic, ": out-of-order stamps: sample ", i, " has stamp ",
                                                     stamps_ns[i], " ns, earlier than sample ", i - 1, "'s ",
                                                     stamps_ns[i - 1], " ns"));
    }
  }
  return absl::OkStatus();
}

namespace {

size_t NearestIndex(const std::vector<int64_t>& stamps, int64_t t) {
  auto it = std::lower_bound(stamps.begin(), stamps.end(), t);
  if (it == stamps.begin()) return 0;
  if (it == stamps.end()) return stamps.size() - 1;
  const size_t hi = static_cast<size_t>(it - stamps.begin());
  return (t - stamps[hi - 1] <= stamps[hi] - t) ? hi - 1 : hi;
}

absl::Status ValidateCamera(const CameraStream& c) {
  if (c.stamps_ns.empty()) return absl::FailedPreconditionError(absl::StrCat("missing topic ", c.topic, ": no images"));
  for (size_t i = 1; i < c.stamps_ns.size(); ++i) {
    if (c.stamps_ns[i] <= c.stamps_ns[i - 1]) {
      return absl::InvalidArgumentError(absl::StrCat(c.topic, ": out-of-order stamps: image ", i, " has stamp ",
                                                     c.stamps_ns[i], " ns, not after image ", i - 1, "'s ",
                                                     c.stamps_ns[i - 1], " ns"));
    }
  }
  return absl::OkStatus();
}

}  // namespace

size_t TimeSeries::Nearest(int64_t stamp_ns) const { return NearestIndex(stamps_ns, stamp_ns); }

absl::StatusOr<cv::Mat> ToGray(const cv::Mat& decoded, int size) {
  if (decoded.empty() || decoded.depth() != CV_8U) {
    return absl::InvalidArgumentError("image is empty or not 8-bit");
  }
  cv::Mat gray;
  switch (decoded.channels()) {
    case 1: gray = decoded; break;
    case 3: cv::cvtColor(decoded, gray, cv::COLOR_BGR2GRAY); break;
    case 4: cv::cvtColor(decoded, gray, cv::COLOR_BGRA2GRAY); break;
    default: return absl::InvalidArgumentError(absl::StrCat("image has ", decoded.channels(), " channels"));
  }
  cv::Mat out;
  cv::resize(gray, out, cv::Size(size, size), 0, 0, cv::INTER_NEAREST);
  return out.isContinuous() ? out : out.clone();
}

absl::Status WriteUdacityLog(DatasetWriter& writer, const std::string& log_name, const std::vector<CameraStream>& cameras,
                             const UdacitySensors& sensors, int size, ImportStats* stats) {
  if (cameras.empty()) return absl::InvalidArgumentError("no cameras to import");
  for (const CameraStream& c : cameras) RETURN_IF_ERROR(ValidateCamera(c));
  const TimeSeries* series[] = {&sensors.steering_wheel_angle, &sensors.speed, &sensors.throttle_pedal,
                                &sensors.brake_pedal};
  for (const TimeSeries* s : series) RETURN_IF_ERROR(s->Validate());

  const CameraStream& front = cameras[0];
  RETURN_IF_ERROR(writer.BeginLog(log_name));
  std::vector<cv::Mat> frames(cameras.size());
  for (size_t i = 0; i < front.stamps_ns.size(); ++i) {
    const int64_t t = front.stamps_ns[i];
    StepFrames step;
    for (size_t c = 0; c < cameras.size(); ++c) {
      const size_t j = c == 0 ? i : NearestIndex(cameras[c].stamps_ns, t);
      if (c > 0) {
        int64_t& gap = stats->max_gap_ns[cameras[c].topic];
        gap = std::max<int64_t>(gap, std::llabs(cameras[c].stamps_ns[j] - t));
      }
      absl::StatusOr<cv::Mat> decoded = cameras[c].decode(j);
      absl::StatusOr<cv::Mat> gray = decoded.ok() ? ToGray(*decoded, size) : decoded.status();
      if (!gray.ok()) {
        return absl::InvalidArgumentError(absl::StrCat(cameras[c].topic, " stamp ", cameras[c].stamps_ns[j],
                                                       ": undecodable image: ", gray.status().message()));
      }
      frames[c] = *gray;
      step.gray.push_back(frames[c].data);
    }
    double raw[4];
    for (int k = 0; k < 4; ++k) {
      const TimeSeries& s = *series[k];
      const size_t j = s.Nearest(t);
      int64_t& gap = stats->max_gap_ns[s.topic];
      gap = std::max<int64_t>(gap, std::llabs(s.stamps_ns[j] - t));
      raw[k] = s.values[j];
    }
    const double angle = raw[0], speed = raw[1], throttle = raw[2], brake = raw[3];
    step.sensors = {QuantizeThrottle(throttle), NormalizeSteering(angle), QuantizeBrake(brake), static_cast<float>(speed),
                    static_cast<float>(angle),  static_cast<float>(throttle), static_cast<float>(brake)};
    absl::Status added = writer.AddStep(step);
    if (!added.ok()) return absl::InvalidArgumentError(absl::StrCat(front.topic, " stamp ", t, ": ", added.message()));
    if (stats->frames == 0) stats->first_stamp_ns = t;
    stats->last_stamp_ns = t;
    ++stats->frames;
  }
  return writer.EndLog();
}

}  // namespace carnet::data
