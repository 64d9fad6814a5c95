// Writes a synthetic dataset (data/synthetic.h), e.g. for the loader benchmark:
//   bazel run -c opt //data:make_synthetic -- --out=/tmp/synth --logs=40 --steps_per_log=500 --size=256
#include <cstdio>
#include <string>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/strings/str_split.h"
#include "core/flag_checks.h"
#include "core/user_path.h"
#include "data/synthetic.h"

ABSL_FLAG(std::string, out, "", "output dataset directory");
ABSL_FLAG(int, logs, 10, "number of logs");
ABSL_FLAG(int, steps_per_log, 200, "steps per log");
ABSL_FLAG(int, size, 256, "frame width and height");
ABSL_FLAG(std::string, cameras, "front", "comma-separated camera names");
ABSL_FLAG(bool, rgb, false, "also store RGB frames");
ABSL_FLAG(bool, segmentation, false, "also store segmentation frames");
ABSL_FLAG(uint64_t, seed, 1, "seed of the synthetic controls");
ABSL_FLAG(bool, overwrite, false, "replace an existing dataset");

int main(int argc, char** argv) {
  absl::ParseCommandLine(argc, argv);
  carnet::ExitOnFlagErrors("make_synthetic", {carnet::FlagNonEmpty("out", absl::GetFlag(FLAGS_out)), carnet::FlagAtLeast("logs", absl::GetFlag(FLAGS_logs), 1),
                                       carnet::FlagAtLeast("steps_per_log", absl::GetFlag(FLAGS_steps_per_log), 1),
                                       carnet::FlagInRange("size", absl::GetFlag(FLAGS_size), 1, 4096),
                                       carnet::FlagNonEmpty("cameras", absl::GetFlag(FLAGS_cameras))});
  carnet::data::SyntheticOptions o;
  const std::string out = carnet::FromCallerDirectory(absl::GetFlag(FLAGS_out));
  o.num_logs = absl::GetFlag(FLAGS_logs);
  o.steps_per_log = absl::GetFlag(FLAGS_steps_per_log);
  o.width = o.height = absl::GetFlag(FLAGS_size);
  o.cameras = absl::StrSplit(absl::GetFlag(FLAGS_cameras), ',');
  o.rgb = absl::GetFlag(FLAGS_rgb);
  o.segmentation = absl::GetFlag(FLAGS_segmentation);
  o.seed = absl::GetFlag(FLAGS_seed);
  o.writer.overwrite = absl::GetFlag(FLAGS_overwrite);
  const absl::Status status = carnet::data::WriteSyntheticDataset(out, o);
  if (!status.ok()) {
    std::fprintf(stderr, "make_synthetic: %s\n", std::string(status.message()).c_str());
    return 1;
  }
  std::printf("wrote %d logs x %d steps to %s\n", o.num_logs, o.steps_per_log, out.c_str());
  return 0;
}
