// A tiny deterministic episodic task for testing and benchmarking the DQN
// machinery: a chain of states 0..n-1 starting at `start`; odd actions move
// right, even ones left. Entering state 0 ends the episode with reward
// `left_reward` (a near, small prize), entering n-1 ends it with reward 1
// (the far, large one); other steps give 0. With gamma close to 1 the
// optimal policy is "always right", and its values are known in closed form.
#ifndef CARNET_RL_CHAIN_TASK_H_
#define CARNET_RL_CHAIN_TASK_H_

#include <cstdint>
#include <vector>

namespace carnet::rl {

struct ChainConfig {
  int num_states = 8;
  int start = 2;
  double left_reward = 0.1;
  int max_steps = 30;  // truncation (not a terminal state)
  int obs_dim = 8;     // one-hot of the state, zero-padded to obs_dim (>= num_states)
};

class ChainTask {
 public:
  struct Step {
    double reward;
    bool terminal;     // reached an end of the chain
    bool episode_end;  // terminal or max_steps reached
  };

  explicit ChainTask(const ChainConfig& config) : config_(config) { Reset(); }
  void Reset() {
    state_ = config_.start;
    steps_ = 0;
  }
  Step Act(int64_t action);
  int state() const { return state_; }
  int steps() const { return steps_; }
  void Restore(int state, int steps) {
    state_ = state;
    steps_ = steps;
  }
  std::vector<float> Observation() const { return OneHot(state_); }
  std::vector<float> OneHot(int state) const;

  // Q*(s, a) for gamma (right = odd action, left = even), s in 1..n-2.
  double OptimalQ(int state, bool right, double gamma) const;

 private:
  ChainConfig config_;
  int state_ = 0;
  int steps_ = 0;
};

}  // namespace carnet::rl

#endif  // CARNET_RL_CHAIN_TASK_H_
