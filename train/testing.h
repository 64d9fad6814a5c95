// The train package's test helpers (core/testing.h has the shared ones, such
// as TestTempDir): the toy stages' registry, running //train:run as a child
// process (so a test can SIGKILL it at a chosen point with --kill_at) and
// reading run directories.
#ifndef CARNET_TRAIN_TESTING_H_
#define CARNET_TRAIN_TESTING_H_

#include <string>
#include <vector>

#include "nlohmann/json.hpp"
#include "train/stage.h"

namespace carnet::train::testing {

// A registry of the toy stages (train/toy_stage.h), made once.
const StageRegistry& ToyStages();

struct ChildExit {
  bool killed = false;  // by SIGKILL
  int code = -1;        // exit code when it exited
  std::string log;      // stdout and stderr
};

// Runs `binary` with `args`, waits, and returns how it ended.
ChildExit RunChild(const std::string& binary, const std::vector<std::string>& args);

// Names in `dir` (without . and ..); empty when it does not exist.
std::vector<std::string> Entries(const std::string& dir);

// The one run directory under `out` ("" when there is not exactly one).
std::string OnlyRunDir(const std::string& out);

// True when the run directory or its checkpoints/ hold a "*.tmp.*" file.
bool HasTemporaries(const std::string& run_dir);

// metrics.jsonl rows without the wall-clock column "epoch_seconds".
std::vector<nlohmann::json> RowsWithoutTimes(const std::string& run_dir);

}  // namespace carnet::train::testing

#endif  // CARNET_TRAIN_TESTING_H_
