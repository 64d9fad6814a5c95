// The fixed columns of a run directory's metrics.csv (CONTRACTS.md), in
// order: written by train/run_dir.cc (training and DQN runs), read by
// reports/run_dir.cc, which checks that a header starts with them. Rows add
// their own columns after these.
#ifndef CARNET_TRAIN_METRICS_COLUMNS_H_
#define CARNET_TRAIN_METRICS_COLUMNS_H_

#include <array>

namespace carnet::train {

inline constexpr std::array<const char*, 7> kMetricsColumns = {
    "stage", "epoch", "train_loss", "val_loss", "val_metric", "lr", "epoch_seconds"};

// The columns that measure time, not the model: they differ between a run
// and its resumed or repeated twin, which agree on every other column.
inline constexpr std::array<const char*, 3> kTimingColumns = {"epoch_seconds", "step_seconds", "eval_seconds"};

}  // namespace carnet::train

#endif  // CARNET_TRAIN_METRICS_COLUMNS_H_
