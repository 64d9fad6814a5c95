// Drives autopilot episodes (random start and goal) and streams them into a
// dataset (data/dataset_writer.h), one log per episode; memory does not grow
// with the number of steps. Each step stores the frames the car saw and the
// sensor row of that moment; its "throttle", "steer", "brake" are the
// controls the autopilot then applied (equal to "desired_*"), so
// (frame_t, controls_t) pairs are what an imitation learner needs.
#ifndef CARNET_ENVS_RECORDER_H_
#define CARNET_ENVS_RECORDER_H_

#include <cstdint>
#include <map>
#include <string>

#include "absl/status/statusor.h"
#include "envs/driving_env.h"

namespace carnet::envs {

struct RecordOptions {
  EnvConfig env;
  int64_t steps = 1000;  // in total, over all episodes
  std::string out;       // dataset directory
  uint64_t seed = 1;     // run seed; episode k resets with EpisodeSeed(seed, k)
  bool overwrite = false;
  bool progress = true;  // print a progress line
};

struct RecordSummary {
  int64_t steps = 0;
  int episodes = 0;
  std::map<std::string, int> endings;  // done reason -> episodes
};

uint64_t EpisodeSeed(uint64_t run_seed, int episode);

absl::StatusOr<RecordSummary> RecordDataset(const RecordOptions& options);

}  // namespace carnet::envs

#endif  // CARNET_ENVS_RECORDER_H_
