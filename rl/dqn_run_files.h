// The files a DQN run writes besides its checkpoints (CONTRACTS.md, "DQN run
// directory"), as text from the run's evaluation curve and episodes: what
// the reports read, so one place spells their columns.
#ifndef CARNET_RL_DQN_RUN_FILES_H_
#define CARNET_RL_DQN_RUN_FILES_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "nlohmann/json.hpp"

namespace carnet::rl {

// Where the strip of one greedy evaluation episode goes, in the run directory.
inline constexpr char kEvalStripFile[] = "samples/evaluation/eval_episode.png";

// eval_curve.csv: agent_step, mean_reward, the reward terms
// (RewardTermNames), mean_length, mean_route_completion; one row per
// evaluation (EvalSummaryJson rows).
std::string CurveCsv(const std::vector<nlohmann::json>& rows);

// train_episodes.csv: episode, end_step, reward, length, done_reason.
std::string EpisodesCsv(const std::vector<nlohmann::json>& rows);

// The evaluations as rows of a training run's metrics.csv (train/run_dir.h),
// so reports read DQN curves like any other: stage "dqn", "epoch" = the
// agent step, val_metric = the mean evaluation reward, the terms as extras.
std::vector<nlohmann::json> MetricsRows(const std::vector<nlohmann::json>& curve, double lr);

// `count` frames evenly spread over the episode, side by side, each labelled
// with its step; PNG bytes.
absl::StatusOr<std::string> StripPng(const std::vector<std::vector<uint8_t>>& frames, int width, int height,
                                     int count);

}  // namespace carnet::rl

#endif  // CARNET_RL_DQN_RUN_FILES_H_
