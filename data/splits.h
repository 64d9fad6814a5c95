// Train/validation/test splits by log (SPEC 2.1: 70/15/15, never inside a
// log, so no window straddles two splits), and each split's report.
#ifndef CARNET_DATA_SPLITS_H_
#define CARNET_DATA_SPLITS_H_

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "data/action_classes.h"
#include "data/dataset.h"
#include "data/windows.h"

namespace carnet::data {

// The name of the split's stream in a run's SeedTree:
// SplitLogs(n, seeds.Seed(kSplitSeedName)).
inline constexpr char kSplitSeedName[] = "data/split";

struct SplitFractions {
  double train = 0.70, val = 0.15, test = 0.15;
};

struct LogSplits {
  std::vector<int> train, val, test;  // log indices, each sorted ascending
};

// Shuffles the logs with `seed` (take it from the run's SeedTree, e.g.
// Seed("data/split")) and cuts the order: val and test get
// round(fraction * num_logs) logs each, at least one each when num_logs >= 3
// and their fraction is positive; train gets the rest. Fractions must be
// non-negative and sum to 1.
absl::StatusOr<LogSplits> SplitLogs(int num_logs, uint64_t seed, const SplitFractions& fractions = SplitFractions());

struct SplitSummary {
  std::string name;
  int num_logs = 0;
  int64_t num_steps = 0;
  int64_t num_windows = 0;
  std::array<int64_t, kNumActionClasses> window_classes{};  // label = class of each window's last frame
};

// Reads every step's throttle/steer/brake of the split's logs (which
// verifies their shards).
absl::StatusOr<SplitSummary> SummarizeSplit(const Dataset& dataset, const std::string& name, const std::vector<int>& logs,
                                            const WindowSpec& spec, const ActionClassOptions& classes);

// {"train": {...}, "val": ..., "test": ...} as one JSON object.
std::string SplitSummariesToJson(const std::vector<SplitSummary>& summaries);

}  // namespace carnet::data

#endif  // CARNET_DATA_SPLITS_H_
