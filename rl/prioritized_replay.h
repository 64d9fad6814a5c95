// Proportional prioritized experience replay (Schaul et al. 2016, as in the
// OpenAI baselines / stable-baselines DQN the paper's hyperparameters come
// from): transition i is drawn with probability p_i^alpha / sum_k p_k^alpha,
// corrected by importance-sampling weights (N P(i))^-beta / max_j (N P(j))^-beta
// with beta annealed linearly to 1; new transitions enter at the largest
// priority seen so far. A fixed-capacity ring: memory is allocated once, in
// the compact storage type of the observations (uint8 frames or float16 /
// float features, never float images), and printed at creation.
#ifndef CARNET_RL_PRIORITIZED_REPLAY_H_
#define CARNET_RL_PRIORITIZED_REPLAY_H_

#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <ATen/core/Tensor.h>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "rl/sum_tree.h"

namespace torch::serialize {
class InputArchive;
class OutputArchive;
}  // namespace torch::serialize

namespace carnet::rl {

// How observations are kept: kUint8 for camera frames (values 0..255 kept
// exactly), kFloat16 / kFloat32 for backbone features.
enum class ObsStorage { kUint8, kFloat16, kFloat32 };
absl::StatusOr<ObsStorage> ParseObsStorage(absl::string_view name);  // "uint8", "float16", "float32"
std::string ObsStorageName(ObsStorage storage);

struct ReplayConfig {
  int64_t capacity = 5000;              // SPEC 4 / paper Table III "buffer size"
  double alpha = 0.6;                   // SPEC 4 "replay alpha"
  double beta_start = 0.4;              // SPEC 4 "replay beta", annealed ...
  double beta_end = 1.0;                // ... linearly to 1 ...
  int64_t beta_anneal_steps = 500000;   // ... over the run (SPEC 4: 500,000 steps)
  double priority_epsilon = 1e-6;       // added to |TD error| (baselines' prioritized_replay_eps)
  ObsStorage storage = ObsStorage::kFloat32;
};

// One stored transition. `discount` is the factor on the bootstrap value of
// `next_obs`: 0 at a terminal state, gamma^n after n rewards otherwise (so
// n-step returns and time-limit truncation need no extra flags).
struct Transition {
  at::Tensor obs;       // shape = the buffer's obs_shape, any numeric dtype
  int64_t action = 0;
  float reward = 0;     // the (n-step discounted) return
  at::Tensor next_obs;
  float discount = 0;
};

struct ReplayBatch {
  std::vector<int64_t> indices;  // slots, for UpdatePriorities
  at::Tensor obs;                // [B, obs_shape...] float32, the stored values
  at::Tensor actions;            // [B] int64
  at::Tensor rewards;            // [B] float32
  at::Tensor next_obs;           // [B, obs_shape...] float32
  at::Tensor discounts;          // [B] float32
  at::Tensor weights;            // [B] float32 importance-sampling weights, max 1
};

class PrioritizedReplay {
 public:
  // Checks the config (capacity >= 1, alpha >= 0, 0 <= beta <= 1, epsilon > 0)
  // and allocates everything; prints one line with the memory it holds.
  static absl::StatusOr<std::unique_ptr<PrioritizedReplay>> Create(const ReplayConfig& config,
                                                                    std::vector<int64_t> obs_shape,
                                                                    uint64_t seed);

  // Stores `t` at the next ring slot (overwriting the oldest when full) at
  // the maximum priority. InvalidArgument for a wrong shape, an action < 0,
  // or a float observation offered to uint8 storage.
  absl::Status Add(const Transition& t);

  // `batch_size` slots drawn proportionally to priority^alpha, one from each
  // of batch_size equal segments of the total mass (stratified, as in the
  // paper), with importance weights for `beta`. Needs size() >= 1.
  absl::StatusOr<ReplayBatch> Sample(int64_t batch_size, double beta);

  // Sets the priority of each slot to (|td_error| + epsilon), kept as that
  // value ^ alpha in the tree; raises the running maximum.
  absl::Status UpdatePriorities(const std::vector<int64_t>& indices, const std::vector<double>& td_errors);

  // beta_start + (beta_end - beta_start) * min(1, step / beta_anneal_steps).
  double BetaAt(int64_t step) const;

  // P(i) of slot i (its share of the total priority mass).
  double Probability(int64_t index) const;

  int64_t size() const { return size_; }
  int64_t capacity() const { return config_.capacity; }
  const std::vector<int64_t>& obs_shape() const { return obs_shape_; }
  const ReplayConfig& config() const { return config_; }
  // Bytes held: both observation arrays, the scalar columns and the trees.
  int64_t MemoryBytes() const;
  std::string Describe() const;

  // Everything, including the sampling RNG, so a reloaded buffer samples the
  // same slots. LoadFrom fails (naming the field) if capacity, storage or
  // obs_shape differ from this buffer's.
  void SaveTo(torch::serialize::OutputArchive& archive) const;
  absl::Status LoadFrom(torch::serialize::InputArchive& archive);

 private:
  PrioritizedReplay(const ReplayConfig& config, std::vector<int64_t> obs_shape, uint64_t seed);

  ReplayConfig config_;
  std::vector<int64_t> obs_shape_;
  at::Tensor obs_, next_obs_;  // [capacity, obs_shape...] in the storage dtype
  std::vector<int64_t> actions_;
  std::vector<float> rewards_, discounts_;
  SumTree tree_;               // leaves hold priority^alpha
  double max_priority_ = 1.0;  // raw priority (before ^alpha) given to new transitions
  int64_t size_ = 0;
  int64_t next_ = 0;
  std::mt19937_64 rng_;
};

}  // namespace carnet::rl

#endif  // CARNET_RL_PRIORITIZED_REPLAY_H_
