// Writes front-camera PNGs (RGB and a colour-coded segmentation) of a town
// under one or more appearances, after driving the autopilot a few steps:
// what envs/docs/ shows.
//   bazel run //envs:snapshot -- --out=$PWD/envs/docs --appearances=default,shifted
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "core/atomic_file.h"
#include "core/flag_checks.h"
#include "core/status_macros.h"
#include "envs/driving_env.h"
#include "core/user_path.h"

ABSL_FLAG(std::string, town, "town01", "town spec");
ABSL_FLAG(std::string, appearances, "default,shifted", "comma-separated appearance specs");
ABSL_FLAG(std::string, out, "", "output directory");
ABSL_FLAG(uint64_t, seed, 1, "episode seed");
ABSL_FLAG(int, steps, 40, "autopilot steps before the snapshot");
ABSL_FLAG(int, size, 128, "image width and height");

namespace carnet::envs {
namespace {

absl::Status WritePng(const std::string& path, const cv::Mat& bgr) {
  std::vector<uchar> png;
  if (!cv::imencode(".png", bgr, png)) return absl::InternalError(absl::StrCat("PNG encoding failed for ", path));
  return WriteFileAtomically(path, std::string(png.begin(), png.end()));
}

absl::Status Snapshot() {
  const std::string out = carnet::FromCallerDirectory(absl::GetFlag(FLAGS_out));
  if (out.empty()) return absl::InvalidArgumentError("--out: an output directory is required");
  RETURN_IF_ERROR(MakeDirs(out));
  const std::string town = absl::GetFlag(FLAGS_town);
  const std::vector<std::string> appearances = absl::StrSplit(absl::GetFlag(FLAGS_appearances), ',');
  for (const std::string& appearance : appearances) {
    EnvConfig config;
    config.town = town;
    config.appearance = appearance;
    config.width = config.height = absl::GetFlag(FLAGS_size);
    config.rgb = true;
    config.segmentation = true;
    ASSIGN_OR_RETURN(std::unique_ptr<DrivingEnv> env, DrivingEnv::Create(config));
    ASSIGN_OR_RETURN(Observation obs, env->Reset(absl::GetFlag(FLAGS_seed)));
    for (int i = 0; i < absl::GetFlag(FLAGS_steps); ++i) {
      ASSIGN_OR_RETURN(StepResult r, env->Step(env->AutopilotControls()));
      obs = std::move(r.observation);
      if (r.done) break;
    }
    const int n = config.width;
    cv::Mat rgb(n, n, CV_8UC3, obs.rgb[0].data()), bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    const std::string stem = absl::StrCat(out, "/", town, "_", appearance, "_front");
    RETURN_IF_ERROR(WritePng(stem + ".png", bgr));
    // Class colours (BGR): other, road, marking, sidewalk, building, vehicle, pedestrian, light.
    static const cv::Vec3b kColors[8] = {{0, 0, 0},     {128, 64, 128}, {50, 234, 157}, {232, 35, 244},
                                         {70, 70, 70},  {142, 0, 0},    {60, 20, 220},  {30, 170, 250}};
    cv::Mat seg(n, n, CV_8UC3);
    for (int i = 0; i < n * n; ++i) seg.at<cv::Vec3b>(i / n, i % n) = kColors[obs.seg[0][i] & 7];
    RETURN_IF_ERROR(WritePng(stem + "_seg.png", seg));
    std::printf("wrote %s.png and %s_seg.png\n", stem.c_str(), stem.c_str());
  }
  return absl::OkStatus();
}

}  // namespace
}  // namespace carnet::envs

int main(int argc, char** argv) {
  absl::ParseCommandLine(argc, argv);
  carnet::ExitOnFlagErrors("snapshot", {carnet::FlagNonEmpty("town", absl::GetFlag(FLAGS_town)), carnet::FlagNonEmpty("appearances", absl::GetFlag(FLAGS_appearances)),
                                 carnet::FlagAtLeast("steps", absl::GetFlag(FLAGS_steps), 0),
                                 carnet::FlagInRange("size", absl::GetFlag(FLAGS_size), 16, 4096)});
  const absl::Status s = carnet::envs::Snapshot();
  if (!s.ok()) {
    std::fprintf(stderr, "snapshot: %s\n", s.ToString().c_str());
    return 1;
  }
  return 0;
}
