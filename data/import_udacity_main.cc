// Imports Udacity recordings (SPEC 2.3) into a carnet dataset, one log per
// bag or directory:
//   bazel run //data:import_udacity -- --bag=a.bag,b.bag --out=DIR
//   bazel run //data:import_udacity -- --csv_dir=extracted1,extracted2 --out=DIR
// Prints one JSON line: frames per log and the largest nearest-sample gap
// of every stream (ms).
#include <cstdio>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/strings/str_split.h"
#include "core/flag_checks.h"
#include "core/user_path.h"
#include "data/udacity_bag.h"
#include "data/udacity_csv.h"
#include "nlohmann/json.hpp"

ABSL_FLAG(std::string, bag, "", "comma-separated rosbag files");
ABSL_FLAG(std::string, csv_dir, "", "comma-separated extracted directories (rostopic CSVs or interpolated.csv)");
ABSL_FLAG(std::string, out, "", "output dataset directory");
ABSL_FLAG(std::string, cameras, "center", "Udacity cameras, center first (center,left,right)");
ABSL_FLAG(int, size, 256, "output frame size (square, nearest-neighbour)");
ABSL_FLAG(bool, missing_pedals_as_zero, false, "interpolated.csv without throttle/brake CSVs: pedals 0");
ABSL_FLAG(bool, overwrite, false, "replace an existing dataset in --out");

namespace {

std::string BaseName(std::string path) {
  while (!path.empty() && path.back() == '/') path.pop_back();
  const size_t slash = path.rfind('/');
  std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  const size_t dot = base.rfind(".bag");
  return dot != std::string::npos && dot + 4 == base.size() ? base.substr(0, dot) : base;
}

int Fail(const absl::Status& s) {
  std::fprintf(stderr, "import_udacity: %s\n", std::string(s.message()).c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  absl::ParseCommandLine(argc, argv);
  carnet::ExitOnFlagErrors("import_udacity", {carnet::FlagNonEmpty("out", absl::GetFlag(FLAGS_out)), carnet::FlagNonEmpty("cameras", absl::GetFlag(FLAGS_cameras)),
                                       carnet::FlagInRange("size", absl::GetFlag(FLAGS_size), 1, 4096)});
  using namespace carnet::data;
  const std::string bags = absl::GetFlag(FLAGS_bag), dirs = absl::GetFlag(FLAGS_csv_dir);
  const std::string out = carnet::FromCallerDirectory(absl::GetFlag(FLAGS_out));
  if (out.empty() || bags.empty() == dirs.empty()) {
    std::fprintf(stderr, "usage: import_udacity (--bag=A.bag[,B.bag] | --csv_dir=DIR[,DIR2]) --out=DIR\n");
    return 2;
  }
  const bool from_bags = !bags.empty();
  std::vector<std::string> inputs = absl::StrSplit(from_bags ? bags : dirs, ',', absl::SkipEmpty());
  for (std::string& input : inputs) input = carnet::FromCallerDirectory(input);
  const std::vector<std::string> cameras = absl::StrSplit(absl::GetFlag(FLAGS_cameras), ',', absl::SkipEmpty());
  const int size = absl::GetFlag(FLAGS_size);
  const nlohmann::json details = {{"inputs", inputs},
                                  {"cameras", cameras},
                                  {"size", size},
                                  {"resize", "nearest"},
                                  {"steering_ratio", kSteeringRatio},
                                  {"throttle_bins", {0, 0.155, 0.3}},
                                  {"throttle_levels", {0, 0.5, 1}},
                                  {"brake_threshold", 0.155},
                                  {"missing_pedals_as_zero", absl::GetFlag(FLAGS_missing_pedals_as_zero)}};
  WriterOptions w;
  w.overwrite = absl::GetFlag(FLAGS_overwrite);
  auto writer = DatasetWriter::Create(out, UdacitySchema(UdacityCameraNames(cameras), size),
                                      {from_bags ? "udacity_bag" : "udacity_csv", details.dump(), 0}, w);
  if (!writer.ok()) return Fail(writer.status());
  nlohmann::json logs = nlohmann::json::array();
  for (const std::string& input : inputs) {
    ImportStats stats;
    absl::Status st;
    if (from_bags) {
      UdacityBagOptions o;
      o.cameras = cameras;
      o.size = size;
      st = ImportUdacityBag(input, BaseName(input), o, **writer, &stats);
    } else {
      UdacityCsvOptions o;
      o.cameras = cameras;
      o.size = size;
      o.missing_pedals_as_zero = absl::GetFlag(FLAGS_missing_pedals_as_zero);
      st = ImportUdacityCsv(input, BaseName(input), o, **writer, &stats);
    }
    if (!st.ok()) return Fail(st);
    nlohmann::json gaps = nlohmann::json::object();
    for (const auto& [stream, gap] : stats.max_gap_ns) gaps[stream] = gap / 1e6;
    logs.push_back({{"log", BaseName(input)}, {"frames", stats.frames}, {"max_gap_ms", gaps}});
  }
  if (absl::Status st = (*writer)->Finish(); !st.ok()) return Fail(st);
  std::printf("%s\n", nlohmann::json({{"out", out}, {"logs", logs}}).dump().c_str());
  return 0;
}
