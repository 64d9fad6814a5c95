#include "rl/chain_task.h"

#include <algorithm>
#include <cmath>

namespace carnet::rl {

ChainTask::Step ChainTask::Act(int64_t action) {
  state_ += (action % 2 == 1) ? 1 : -1;
  ++steps_;
  Step step{0.0, false, false};
  if (state_ == 0) {
    step = {config_.left_reward, true, true};
  } else if (state_ == config_.num_states - 1) {
    step = {1.0, true, true};
  }
  step.episode_end = step.terminal || steps_ >= config_.max_steps;
  return step;
}

std::vector<float> ChainTask::OneHot(int state) const {
  std::vector<float> v(std::max(config_.obs_dim, config_.num_states), 0.f);
  v[state] = 1.f;
  return v;
}

double ChainTask::OptimalQ(int state, bool right, double gamma) const {
  // Value iteration over the chain (the step limit ignored): Q(s, a) =
  // r(s, a) + gamma V(s'), with V = 0 at both ends.
  const int n = config_.num_states;
  std::vector<double> v(n, 0.0);
  const auto q = [&](int s, bool r) {
    const int next = s + (r ? 1 : -1);
    if (next == 0) return config_.left_reward;
    if (next == n - 1) return 1.0;
    return gamma * v[next];
  };
  for (int sweep = 0; sweep < 4 * n; ++sweep) {
    for (int s = 1; s < n - 1; ++s) v[s] = std::max(q(s, true), q(s, false));
  }
  return q(state, right);
}

}  // namespace carnet::rl
