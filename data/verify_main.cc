// Checks a whole dataset: manifest, every shard's size, header, checksum and
// sensor values; then prints each split's size and action-class histogram.
//   bazel run //data:verify -- DIR [--run_seed=N] [--num_frames=5 --delta=4]
// Exit 0 and one JSON line on success; a message naming the file, log and
// step and exit 1 on the first problem.
#include <cstdio>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/strings/str_cat.h"
#include "core/flag_checks.h"
#include "core/progress.h"
#include "core/seeding.h"
#include "core/user_path.h"
#include "data/dataset.h"
#include "data/splits.h"
#include "nlohmann/json.hpp"

ABSL_FLAG(uint64_t, run_seed, 0, "run seed; the splits use its \"data/split\" stream, as the trainers do");
ABSL_FLAG(int, num_frames, 5, "frames per window");
ABSL_FLAG(int, delta, 4, "steps between a window's frames");
ABSL_FLAG(bool, coasting_as_braking, false, "the reference code's coasting quirk (SPEC 2.2)");

namespace carnet::data {
namespace {

absl::Status Verify(const std::string& dir) {
  OpenOptions options;
  options.verify_on_first_read = true;
  auto opened = Dataset::Open(dir, options);
  if (!opened.ok()) return opened.status();
  const Dataset& ds = **opened;
  int64_t shards = 0;
  for (int l = 0; l < ds.num_logs(); ++l) shards += static_cast<int64_t>(ds.log(l).shards.size());
  Progress progress("verify", shards, "shards", 10.0);
  int64_t done = 0;
  for (int l = 0; l < ds.num_logs(); ++l) {
    for (int s = 0; s < static_cast<int>(ds.log(l).shards.size()); ++s) {
      if (absl::Status st = ds.VerifyShard(l, s); !st.ok()) return st;
      progress.Update(++done);
    }
  }
  progress.Finish();

  const WindowSpec spec{absl::GetFlag(FLAGS_num_frames), absl::GetFlag(FLAGS_delta)};
  ActionClassOptions classes;
  classes.coasting_as_braking = absl::GetFlag(FLAGS_coasting_as_braking);
  auto splits = SplitLogs(ds.num_logs(), DeriveSeed(absl::GetFlag(FLAGS_run_seed), kSplitSeedName));
  if (!splits.ok()) return splits.status();
  std::vector<SplitSummary> summaries;
  for (const auto& [name, logs] : {std::pair{"train", splits->train}, {"val", splits->val}, {"test", splits->test}}) {
    auto summary = SummarizeSplit(ds, name, logs, spec, classes);
    if (!summary.ok()) return summary.status();
    summaries.push_back(*summary);
  }
  nlohmann::json out = {{"dataset", dir},
                        {"ok", true},
                        {"logs", ds.num_logs()},
                        {"steps", ds.total_steps()},
                        {"shards", shards},
                        {"source", ds.manifest().provenance.source},
                        {"splits", nlohmann::json::parse(SplitSummariesToJson(summaries))}};
  std::printf("%s\n", out.dump().c_str());
  return absl::OkStatus();
}

}  // namespace
}  // namespace carnet::data

int main(int argc, char** argv) {
  std::vector<char*> args = absl::ParseCommandLine(argc, argv);
  carnet::ExitOnFlagErrors("verify", {carnet::FlagAtLeast("num_frames", absl::GetFlag(FLAGS_num_frames), 1),
                               carnet::FlagAtLeast("delta", absl::GetFlag(FLAGS_delta), 1)});
  if (args.size() != 2) {
    std::fprintf(stderr, "usage: verify DIR [--run_seed=N --num_frames=5 --delta=4]\n");
    return 2;
  }
  const absl::Status status = carnet::data::Verify(carnet::FromCallerDirectory(args[1]));
  if (!status.ok()) {
    std::fprintf(stderr, "verify: FAILED: %s\n", std::string(status.message()).c_str());
    return 1;
  }
  return 0;
}
