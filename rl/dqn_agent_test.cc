#include "rl/dqn_agent.h"

#include <torch/nn.h>
#include <torch/serialize.h>
#include <torch/utils.h>

#include <cstdlib>
#include <map>
#include <tuple>

#include "core/testing.h"
#include "core/torch_runtime.h"
#include "gtest/gtest.h"
#include "rl/chain_task.h"

namespace carnet::rl {
namespace {

at::Tensor Obs(const std::vector<float>& v) { return torch::tensor(v); }

// The chain task of rl/chain_task.h with 2 actions (0 left, 1 right).
DqnConfig ChainConfig2() {
  DqnConfig c;
  c.num_actions = 2;
  c.gamma = 0.9;
  c.learning_starts = 100;
  c.target_update_period = 100;
  c.epsilon_decay_steps = 500;
  c.epsilon_end = 0.05;
  c.replay.capacity = 5000;
  c.replay.beta_anneal_steps = 1000;
  c.replay.storage = ObsStorage::kFloat16;
  return c;
}

std::unique_ptr<DqnAgent> MakeAgent(const DqnConfig& config, std::shared_ptr<FeatureExtractor> backbone,
                                    int64_t obs_dim, uint64_t seed) {
  auto agent = DqnAgent::Create(config, std::move(backbone), {obs_dim}, seed);
  EXPECT_TRUE(agent.ok()) << agent.status();
  return std::move(agent).value();
}

// `n` epsilon-greedy steps of `agent` on `task`, resetting at episode ends.
void RunSteps(DqnAgent& agent, ChainTask& task, int n) {
  for (int i = 0; i < n; ++i) {
    const at::Tensor obs = Obs(task.Observation());
    const int64_t action = agent.Act(obs);
    const ChainTask::Step step = task.Act(action);
    const at::Tensor next = Obs(task.Observation());
    ASSERT_TRUE(agent.Observe(obs, action, step.reward, next, step.terminal, step.episode_end).ok());
    if (step.episode_end) task.Reset();
  }
}

bool SameTensors(const std::vector<at::Tensor>& a, const std::vector<at::Tensor>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (!torch::equal(a[i], b[i])) return false;
  }
  return true;
}

std::vector<at::Tensor> Clones(const std::vector<at::Tensor>& v) {
  std::vector<at::Tensor> out;
  for (const at::Tensor& t : v) out.push_back(t.detach().clone());
  return out;
}

TEST(DqnAgent, RejectsBadConfig) {
  DqnConfig c;
  c.n_step = 0;
  const auto agent = DqnAgent::Create(c, MakeIdentityExtractor(4), {4}, 1);
  ASSERT_FALSE(agent.ok());
  EXPECT_NE(std::string(agent.status().message()).find("n_step"), std::string::npos);
}

TEST(DqnAgent, HeadHasTheControllerWidths) {
  // SPEC 1.4: 256 > 128 > 128 > 64 > 9 has 58,249 parameters.
  auto agent = MakeAgent(DqnConfig(), MakeIdentityExtractor(256), 256, 1);
  EXPECT_EQ(agent->HeadParameterCount(), 58249);
  // The target starts as a copy of the online head.
  EXPECT_TRUE(SameTensors(agent->OnlineParameters(), agent->TargetParameters()));
}

// n = 3, gamma 0.5, from state 2 always right: 2 -> 3 -> ... -> 7 (end, +1).
// Transitions: (2: return 0, discount 0.125, next 5), (3: 0, 0.125, next 6),
// then the terminal step flushes the rest with discount 0: (4: 0.25),
// (5: 0.5), (6: 1), all with next state 7.
TEST(DqnAgent, BuildsNStepTransitions) {
  DqnConfig c = ChainConfig2();
  c.n_step = 3;
  c.gamma = 0.5;
  c.learning_starts = 1000000;  // no training: only the replay's content is checked
  c.replay.capacity = 16;
  auto agent = MakeAgent(c, MakeIdentityExtractor(8), 8, 1);
  ChainTask task(ChainConfig{});
  for (int i = 0; i < 5; ++i) {
    const at::Tensor obs = Obs(task.Observation());
    const ChainTask::Step step = task.Act(1);
    ASSERT_TRUE(agent->Observe(obs, 1, step.reward, Obs(task.Observation()), step.terminal, step.episode_end).ok());
  }
  EXPECT_EQ(agent->replay().size(), 5);
  // state -> (return, discount, next state)
  const std::map<int64_t, std::tuple<float, float, int64_t>> expected = {
      {2, {0.f, 0.125f, 5}}, {3, {0.f, 0.125f, 6}}, {4, {0.25f, 0.f, 7}}, {5, {0.5f, 0.f, 7}}, {6, {1.f, 0.f, 7}}};
  auto batch = agent->replay().Sample(64, 0.4);
  ASSERT_TRUE(batch.ok());
  for (int64_t k = 0; k < 64; ++k) {
    const int64_t s = batch->obs[k].argmax().item<int64_t>();
    ASSERT_EQ(expected.count(s), 1u) << s;
    EXPECT_EQ(batch->rewards[k].item<float>(), std::get<0>(expected.at(s)));
    EXPECT_EQ(batch->discounts[k].item<float>(), std::get<1>(expected.at(s)));
    EXPECT_EQ(batch->next_obs[k].argmax().item<int64_t>(), std::get<2>(expected.at(s)));
    EXPECT_EQ(batch->actions[k].item<int64_t>(), 1);
  }
}

// From state 2 of an 8-state chain, left pays 0.1 after one step, right pays
// 1 after five: with gamma 0.9 the optimal policy is always right. Within
// 1,000 steps (900 updates, SPEC 4's lr 5e-3 and batch 64, the controller's
// widths) the greedy policy must be optimal in every state and every Q
// value within 0.05 of Q* (value iteration). (In trial runs seeds 1, 3 and
// 42 were optimal from the step-750 check on, max errors 0.008 to 0.025.)
TEST(DqnAgent, LearnsTheChainToTheOptimalPolicy) {
  SetTorchThreads(1);
  const DqnConfig c = ChainConfig2();
  auto agent = MakeAgent(c, MakeIdentityExtractor(8), 8, 42);
  ChainTask task(ChainConfig{});
  int64_t first_optimal = -1;
  for (int block = 0; block < 4; ++block) {
    RunSteps(*agent, task, 250);
    bool optimal = true;
    for (int s = 1; s <= 6; ++s) optimal &= agent->Greedy(Obs(task.OneHot(s))) == 1;
    if (optimal && first_optimal < 0) first_optimal = agent->steps();
    if (!optimal) first_optimal = -1;
  }
  std::printf("greedy policy optimal (and stayed so) from step %lld; %lld updates; last loss %.3g\n",
              static_cast<long long>(first_optimal), static_cast<long long>(agent->updates()), agent->last_loss());
  ASSERT_GT(first_optimal, 0);
  EXPECT_LE(first_optimal, 1000);
  double max_error = 0;
  for (int s = 1; s <= 6; ++s) {
    const at::Tensor q = agent->QValues(Obs(task.OneHot(s)).unsqueeze(0))[0];
    for (int a = 0; a < 2; ++a) {
      const double err = std::abs(q[a].item<double>() - task.OptimalQ(s, a == 1, c.gamma));
      std::printf("Q(%d,%s) = %.4f, Q* = %.4f\n", s, a == 1 ? "right" : "left", q[a].item<double>(),
                  task.OptimalQ(s, a == 1, c.gamma));
      max_error = std::max(max_error, err);
    }
  }
  std::printf("max |Q - Q*| over states 1..6: %.4f\n", max_error);
  EXPECT_LT(max_error, 0.05);
}

// A backbone with BatchNorm (whose running statistics would move in train
// mode) stays bitwise the same through training; the head does learn.
TEST(DqnAgent, BackboneStaysFrozenBitwise) {
  SetTorchThreads(1);
  torch::manual_seed(5);
  auto module = std::make_shared<torch::nn::SequentialImpl>(torch::nn::Linear(8, 16), torch::nn::BatchNorm1d(16),
                                                            torch::nn::ReLU());
  module->train();
  auto backbone = MakeModuleExtractor(
      module, [module](const at::Tensor& x) { return module->forward(x); }, 16);
  const std::vector<at::Tensor> before = Clones(backbone->StateTensors());
  ASSERT_EQ(before.size(), 7u);  // linear weight, bias; BN weight, bias, running mean, var, batches tracked
  DqnConfig c = ChainConfig2();
  c.learning_starts = 50;
  auto agent = MakeAgent(c, backbone, 8, 3);
  const std::vector<at::Tensor> head_before = Clones(agent->OnlineParameters());
  ChainTask task(ChainConfig{});
  RunSteps(*agent, task, 150);
  EXPECT_EQ(agent->updates(), 100);
  EXPECT_TRUE(SameTensors(backbone->StateTensors(), before));
  for (const at::Tensor& p : module->parameters()) EXPECT_FALSE(p.requires_grad());
  EXPECT_FALSE(SameTensors(agent->OnlineParameters(), head_before));
}

// 240 steps in one go equal 117 steps, a checkpoint, a fresh agent (another
// seed, so nothing can come from construction) loading it, and 123 more:
// both heads, Adam's state (through the parameters it moves), the replay's next samples and the next actions bitwise.
TEST(DqnAgent, ResumeEqualsUninterrupted) {
  SetTorchThreads(1);
  DqnConfig c = ChainConfig2();
  c.n_step = 3;  // pending n-step rewards must survive the checkpoint too
  c.learning_starts = 50;
  c.target_update_period = 40;
  ChainTask straight_task(ChainConfig{});
  auto straight = MakeAgent(c, MakeIdentityExtractor(8), 8, 9);
  RunSteps(*straight, straight_task, 240);

  ChainTask first_task(ChainConfig{});
  auto first = MakeAgent(c, MakeIdentityExtractor(8), 8, 9);
  RunSteps(*first, first_task, 117);
  ASSERT_NE(first_task.steps(), 0);  // mid-episode, so the pending n-step rewards matter
  const std::string path = TestTempDir("dqn_resume.pt");
  ASSERT_TRUE(first->Save(path).ok());
  const int state = first_task.state(), episode_steps = first_task.steps();
  first.reset();

  auto resumed = MakeAgent(c, MakeIdentityExtractor(8), 8, 12345);
  ASSERT_TRUE(resumed->Load(path).ok());
  ChainTask resumed_task(ChainConfig{});
  resumed_task.Restore(state, episode_steps);
  RunSteps(*resumed, resumed_task, 123);

  EXPECT_EQ(resumed->steps(), straight->steps());
  EXPECT_EQ(resumed->updates(), straight->updates());
  EXPECT_EQ(resumed->last_loss(), straight->last_loss());
  EXPECT_TRUE(SameTensors(resumed->OnlineParameters(), straight->OnlineParameters()));
  EXPECT_TRUE(SameTensors(resumed->TargetParameters(), straight->TargetParameters()));
  auto a = straight->replay().Sample(64, 0.5);
  auto b = resumed->replay().Sample(64, 0.5);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->indices, b->indices);
  EXPECT_TRUE(torch::equal(a->weights, b->weights));
  for (int i = 0; i < 20; ++i) {
    const at::Tensor obs = Obs(straight_task.OneHot(1 + i % 6));
    EXPECT_EQ(straight->Act(obs), resumed->Act(obs));
  }
  // Loading into an agent of another shape fails and says why.
  DqnConfig other = c;
  other.num_actions = 3;
  auto wrong = MakeAgent(other, MakeIdentityExtractor(8), 8, 1);
  const absl::Status status = wrong->Load(path);
  EXPECT_EQ(status.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(std::string(status.message()).find("num_actions"), std::string::npos);
}

// A checkpoint whose head does not fit (other hidden widths), or one written
// before the flat Q head (sub-archives "online"/"target"/"optimizer"), is
// refused with its file and field named, and the agent is left as it was.
TEST(DqnAgent, RefusesCheckpointsOfAnotherHead) {
  SetTorchThreads(1);
  DqnConfig c = ChainConfig2();
  ChainTask task(ChainConfig{});
  auto agent = MakeAgent(c, MakeIdentityExtractor(8), 8, 3);
  RunSteps(*agent, task, 150);
  const std::vector<at::Tensor> before = Clones(agent->OnlineParameters());

  DqnConfig narrow = c;
  narrow.hidden = {16, 16};
  auto other = MakeAgent(narrow, MakeIdentityExtractor(8), 8, 4);
  const std::string path = TestTempDir("dqn_other_head.pt");
  ASSERT_TRUE(other->Save(path).ok());
  absl::Status status = agent->Load(path);
  EXPECT_EQ(status.code(), absl::StatusCode::kFailedPrecondition) << status;
  EXPECT_NE(std::string(status.message()).find(path + ": online_head has "), std::string::npos) << status;
  EXPECT_TRUE(SameTensors(agent->OnlineParameters(), before));
  EXPECT_EQ(agent->steps(), 150);

  torch::serialize::OutputArchive old_format, online;
  old_format.write("num_actions", c10::IValue(c.num_actions));
  old_format.write("online", online);
  const std::string old_path = TestTempDir("dqn_old_format.pt");
  old_format.save_to(old_path);
  status = agent->Load(old_path);
  EXPECT_EQ(status.code(), absl::StatusCode::kFailedPrecondition) << status;
  EXPECT_NE(std::string(status.message()).find("no \"online_head\""), std::string::npos) << status;
  EXPECT_TRUE(SameTensors(agent->OnlineParameters(), before));
}

}  // namespace
}  // namespace carnet::rl
