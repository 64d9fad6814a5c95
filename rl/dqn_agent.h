// DQN (Mnih et al.) with proportional prioritized replay on top of a frozen
// feature extractor: only the fully connected Q head learns (paper Sec.
// IV-D). Online and target heads, epsilon-greedy exploration on its own
// seeded stream, n-step targets (1 by default, SPEC 4), Huber or squared
// TD loss weighted by the importance-sampling weights, optional double Q.
// Same seed + same thread count => bitwise the same agent; Save/Load carry
// every bit of state (both heads, Adam, replay, RNGs, pending n-step
// rewards), so a resumed run equals an uninterrupted one.
#ifndef CARNET_RL_DQN_AGENT_H_
#define CARNET_RL_DQN_AGENT_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <ATen/core/Tensor.h>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "rl/feature_extractor.h"
#include "rl/prioritized_replay.h"

namespace carnet::rl {

// Values marked SPEC 4 are the paper's Table III; the others are the
// defaults of stable-baselines' DQN, whose hyperparameter names (prioritized
// replay alpha/beta, N-step) the paper's table uses.
struct DqnConfig {
  int64_t num_actions = 9;                       // SPEC 4: 3 steering x 3 acceleration
  std::vector<int64_t> hidden = {128, 128, 64};  // SPEC 1.4: the imitation controller's widths
  double learning_rate = 5e-3;                   // SPEC 4 (Adam)
  int64_t batch_size = 64;                       // SPEC 4
  int n_step = 1;                                // SPEC 4 "N-step Q"
  double gamma = 0.99;                           // stable-baselines
  int64_t learning_starts = 1000;                // stable-baselines: steps before the first update
  int64_t train_period = 1;                      // stable-baselines train_freq: an update every step
  int64_t target_update_period = 500;            // stable-baselines, in agent steps
  bool huber = true;                             // smooth L1 (delta 1), as DQN; false: squared error / 2
  bool double_q = true;                          // stable-baselines
  double grad_clip_norm = 10.0;                  // baselines' grad_norm_clipping; <= 0 turns it off
  double epsilon_start = 1.0;                    // linear decay ...
  double epsilon_end = 0.02;                     // ... to stable-baselines' exploration_final_eps ...
  int64_t epsilon_decay_steps = 50000;           // ... over exploration_fraction 0.1 of 500k steps
  ReplayConfig replay;
};

// Checks ranges (num_actions >= 1, batch >= 1, n_step >= 1, 0 <= gamma <= 1,
// lr > 0, ...), naming the field.
absl::Status ValidateDqnConfig(const DqnConfig& config);

class DqnAgent {
 public:
  // `obs_shape` is one observation as stored in the replay (its dtype is the
  // replay's storage); `backbone` maps batches of them to features.
  static absl::StatusOr<std::unique_ptr<DqnAgent>> Create(const DqnConfig& config,
                                                          std::shared_ptr<FeatureExtractor> backbone,
                                                          std::vector<int64_t> obs_shape, uint64_t seed);
  ~DqnAgent();

  // Epsilon-greedy action for one observation at the current step (draws
  // from the exploration stream).
  int64_t Act(const at::Tensor& obs);
  // The greedy action (no randomness), e.g. for evaluation.
  int64_t Greedy(const at::Tensor& obs);
  // Online Q values [B, num_actions] of a batch of observations.
  at::Tensor QValues(const at::Tensor& obs_batch);

  // Records one environment step and trains when due. `terminal`: next_obs
  // ends the episode for good (no bootstrap); `episode_end`: the episode
  // stops here, terminal or truncated (a truncated one still bootstraps).
  absl::Status Observe(const at::Tensor& obs, int64_t action, float reward, const at::Tensor& next_obs,
                       bool terminal, bool episode_end);

  double Epsilon() const;
  int64_t steps() const;
  int64_t updates() const;
  double last_loss() const;  // NaN before the first update
  const DqnConfig& config() const;
  PrioritizedReplay& replay();
  // Parameters of the online and target heads, in registration order.
  std::vector<at::Tensor> OnlineParameters() const;
  std::vector<at::Tensor> TargetParameters() const;
  int64_t HeadParameterCount() const;

  // Initialises both heads from `weights` (e.g. the imitation controller):
  // tensors in the head's order (weight, bias per layer), shapes checked.
  absl::Status WarmStartHead(const std::vector<at::Tensor>& weights);

  // One atomic file with everything the agent's future depends on.
  absl::Status Save(const std::string& path) const;
  // Restores a Save()d agent into one built with the same config and shape.
  absl::Status Load(const std::string& path);

 private:
  struct Impl;
  explicit DqnAgent(std::unique_ptr<Impl> impl);
  absl::Status TrainStep();
  std::unique_ptr<Impl> impl_;
};

}  // namespace carnet::rl

#endif  // CARNET_RL_DQN_AGENT_H_
