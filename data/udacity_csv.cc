#include "data/udacity_csv.h"

#include <dirent.h>
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>

#include "absl/strings/ascii.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "core/status_macros.h"
#include "opencv2/imgcodecs.hpp"

namespace carnet::data {
namespace {

bool Exists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

// A CSV file with a header row; cells split on ',' (the rostopic and
// interpolated.csv forms never quote).
struct Csv {
  std::string path;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;

  static absl::StatusOr<Csv> Read(const std::string& path) {
    std::ifstream in(path);
    if (!in) return absl::NotFoundError(absl::StrCat("cannot open ", path));
    Csv csv;
    csv.path = path;
    std::string line;
    if (!std::getline(in, line)) return absl::InvalidArgumentError(absl::StrCat(path, ": empty file, expected a header"));
    for (auto cell : absl::StrSplit(absl::StripAsciiWhitespace(line), ',')) {
      csv.header.emplace_back(absl::StripAsciiWhitespace(cell));
    }
    while (std::getline(in, line)) {
      if (absl::StripAsciiWhitespace(line).empty()) continue;
      std::vector<std::string> row;
      for (auto cell : absl::StrSplit(absl::StripAsciiWhitespace(line), ',')) {
        row.emplace_back(absl::StripAsciiWhitespace(cell));
      }
      if (row.size() != csv.header.size()) {
        return absl::InvalidArgumentError(absl::StrCat(path, " line ", csv.rows.size() + 2, ": ", row.size(),
                                                       " cells, the header has ", csv.header.size()));
      }
      csv.rows.push_back(std::move(row));
    }
    return csv;
  }

  absl::StatusOr<size_t> Column(const std::string& name) const {
    auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) {
      return absl::InvalidArgumentError(
          absl::StrCat(path, ": no column \"", name, "\" (columns: ", absl::StrJoin(header, ", "), ")"));
    }
    return static_cast<size_t>(it - header.begin());
  }

  template <typename T>
  absl::StatusOr<T> Number(size_t row, size_t column) const {
    T v;
    const std::string& cell = rows[row][column];
    bool ok;
    if constexpr (std::is_same_v<T, int64_t>) {
      ok = absl::SimpleAtoi(cell, &v);
    } else {
      ok = absl::SimpleAtod(cell, &v);
    }
    if (!ok) {
      return absl::InvalidArgumentError(
          absl::StrCat(path, " line ", row + 2, " column ", header[column], ": \"", cell, "\" is not a number"));
    }
    // Every cell read is checked, not only those nearest a camera frame: a
    // NaN anywhere in a stream means the recording is damaged.
    if constexpr (std::is_floating_point_v<T>) {
      if (!std::isfinite(v)) {
        return absl::InvalidArgumentError(
            absl::StrCat(path, " line ", row + 2, " column ", header[column], ": \"", cell, "\" is not finite"));
      }
    }
    return v;
  }
};

// A series from one CSV: time column `time`, value column `value`.
absl::StatusOr<TimeSeries> ReadSeries(const std::string& path, const std::string& time, const std::string& value) {
  if (!Exists(path)) return absl::FailedPreconditionError(absl::StrCat("missing topic: ", path, " does not exist"));
  ASSIGN_OR_RETURN(const Csv csv, Csv::Read(path));
  ASSIGN_OR_RETURN(const size_t tc, csv.Column(time));
  ASSIGN_OR_RETURN(const size_t vc, csv.Column(value));
  TimeSeries s;
  s.topic = absl::StrCat(path, " ", value);
  for (size_t r = 0; r < csv.rows.size(); ++r) {
    ASSIGN_OR_RETURN(const int64_t t, csv.Number<int64_t>(r, tc));
    ASSIGN_OR_RETURN(const double v, csv.Number<double>(r, vc));
    s.stamps_ns.push_back(t);
    s.values.push_back(v);
  }
  RETURN_IF_ERROR(s.Validate());
  return s;
}

CameraStream FileCamera(const std::string& name, const std::string& topic, std::vector<int64_t> stamps,
                        std::vector<std::string> paths) {
  CameraStream c;
  c.name = name;
  c.topic = topic;
  c.stamps_ns = std::move(stamps);
  c.decode = [paths = std::move(paths)](size_t i) -> absl::StatusOr<cv::Mat> {
    cv::Mat m = cv::imread(paths[i], cv::IMREAD_COLOR);
    if (m.empty()) return absl::InvalidArgumentError(absl::StrCat("OpenCV cannot decode ", paths[i]));
    return m;
  };
  return c;
}

// Images named <stamp ns>.<jpg|jpeg|png> in dir/camera/, by stamp.
absl::StatusOr<CameraStream> ImageDirCamera(const std::string& dir, const std::string& camera, const std::string& name) {
  const std::string sub = absl::StrCat(dir, "/", camera);
  DIR* d = opendir(sub.c_str());
  if (d == nullptr) return absl::FailedPreconditionError(absl::StrCat("missing topic: camera directory ", sub));
  std::vector<std::pair<int64_t, std::string>> files;
  while (dirent* e = readdir(d)) {
    const std::string n = e->d_name;
    const size_t dot = n.rfind('.');
    if (dot == std::string::npos) continue;
    const std::string ext = absl::AsciiStrToLower(n.substr(dot + 1));
    int64_t stamp;
    if ((ext == "jpg" || ext == "jpeg" || ext == "png") && absl::SimpleAtoi(n.substr(0, dot), &stamp)) {
      files.emplace_back(stamp, absl::StrCat(sub, "/", n));
    }
  }
  closedir(d);
  std::sort(files.begin(), files.end());
  std::vector<int64_t> stamps;
  std::vector<std::string> paths;
  for (auto& [s, p] : files) {
    stamps.push_back(s);
    paths.push_back(std::move(p));
  }
  return FileCamera(name, sub, std::move(stamps), std::move(paths));
}

absl::Status PedalSeries(const std::string& dir, bool missing_as_zero, const TimeSeries& like, UdacitySensors* s) {
  const std::string throttle = absl::StrCat(dir, "/throttle_report.csv"), brake = absl::StrCat(dir, "/brake_report.csv");
  if (missing_as_zero && !Exists(throttle) && !Exists(brake)) {
    s->throttle_pedal = {"(no throttle_report.csv: zeros)", {like.stamps_ns.front()}, {0.0}};
    s->brake_pedal = {"(no brake_report.csv: zeros)", {like.stamps_ns.front()}, {0.0}};
    return absl::OkStatus();
  }
  ASSIGN_OR_RETURN(s->throttle_pedal, ReadSeries(throttle, "%time", "field.pedal_output"));
  ASSIGN_OR_RETURN(s->brake_pedal, ReadSeries(brake, "%time", "field.pedal_output"));
  return absl::OkStatus();
}

}  // namespace

std::vector<std::string> UdacityCameraNames(const std::vector<std::string>& udacity_cameras) {
  std::vector<std::string> out;
  for (const auto& c : udacity_cameras) out.push_back(c == "center" ? "front" : c);
  return out;
}

absl::Status ImportUdacityCsv(const std::string& dir, const std::string& log_name, const UdacityCsvOptions& options,
                              DatasetWriter& writer, ImportStats* stats) {
  if (options.cameras.empty() || options.cameras[0] != "center") {
    return absl::InvalidArgumentError("udacity csv: the first camera must be \"center\" (the reference)");
  }
  const std::vector<std::string> names = UdacityCameraNames(options.cameras);
  std::vector<CameraStream> cameras;
  UdacitySensors sensors;
  const std::string interpolated = absl::StrCat(dir, "/interpolated.csv");
  if (Exists(interpolated)) {
    ASSIGN_OR_RETURN(const Csv csv, Csv::Read(interpolated));
    ASSIGN_OR_RETURN(const size_t tc, csv.Column("timestamp"));
    ASSIGN_OR_RETURN(const size_t fc, csv.Column("frame_id"));
    ASSIGN_OR_RETURN(const size_t nc, csv.Column("filename"));
    ASSIGN_OR_RETURN(const size_t ac, csv.Column("angle"));
    ASSIGN_OR_RETURN(const size_t sc, csv.Column("speed"));
    std::map<std::string, std::pair<std::vector<int64_t>, std::vector<std::string>>> frames;  // frame_id -> stamps, paths
    sensors.steering_wheel_angle.topic = absl::StrCat(interpolated, " angle");
    sensors.speed.topic = absl::StrCat(interpolated, " speed");
    for (size_t r = 0; r < csv.rows.size(); ++r) {
      ASSIGN_OR_RETURN(const int64_t t, csv.Number<int64_t>(r, tc));
      ASSIGN_OR_RETURN(const double angle, csv.Number<double>(r, ac));
      ASSIGN_OR_RETURN(const double speed, csv.Number<double>(r, sc));
      auto& [stamps, paths] = frames[csv.rows[r][fc]];
      stamps.push_back(t);
      paths.push_back(absl::StrCat(dir, "/", csv.rows[r][nc]));
      sensors.steering_wheel_angle.stamps_ns.push_back(t);
      sensors.steering_wheel_angle.values.push_back(angle);
      sensors.speed.stamps_ns.push_back(t);
      sensors.speed.values.push_back(speed);
    }
    for (size_t c = 0; c < options.cameras.size(); ++c) {
      const std::string frame_id = absl::StrCat(options.cameras[c], "_camera");
      auto& [stamps, paths] = frames[frame_id];
      cameras.push_back(FileCamera(names[c], absl::StrCat(interpolated, " frame_id ", frame_id), stamps, paths));
    }
    // Rows of all cameras interleave: the merged sensor series must be sorted.
    RETURN_IF_ERROR(sensors.steering_wheel_angle.Validate());
    RETURN_IF_ERROR(PedalSeries(dir, options.missing_pedals_as_zero, sensors.speed, &sensors));
  } else {
    for (size_t c = 0; c < options.cameras.size(); ++c) {
      ASSIGN_OR_RETURN(CameraStream cam, ImageDirCamera(dir, options.cameras[c], names[c]));
      cameras.push_back(std::move(cam));
    }
    const std::string steering = absl::StrCat(dir, "/steering_report.csv");
    ASSIGN_OR_RETURN(sensors.steering_wheel_angle, ReadSeries(steering, "%time", "field.steering_wheel_angle"));
    ASSIGN_OR_RETURN(sensors.speed, ReadSeries(steering, "%time", "field.speed"));
    RETURN_IF_ERROR(PedalSeries(dir, /*missing_as_zero=*/false, sensors.speed, &sensors));
  }
  return WriteUdacityLog(writer, log_name, cameras, sensors, options.size, stats);
}

}  // namespace carnet::data
