#include "rl/dqn_training.h"

#include <torch/types.h>
#include <torch/utils.h>

#include <cstdlib>
#include <string>

#include <gtest/gtest.h>

#include "core/atomic_file.h"
#include "core/testing.h"
#include "core/torch_runtime.h"
#include "models/architecture.h"
#include "models/carnet.h"
#include "models/controller.h"
#include "models/state_dict.h"
#include "rl/dqn_agent.h"
#include "rl/driving_backbone.h"

namespace carnet::rl {
namespace {

models::Architecture Arch() { return *models::LoadArchitecture("ae_64_64"); }

std::unique_ptr<DrivingBackbone> RandomCarnet(TensorDict* weights_out = nullptr, uint64_t torch_seed = 11) {
  SeedTorch(torch_seed);
  models::CarnetOptions options;
  options.num_sensors = 4;
  models::ImitationController controller(models::Carnet(Arch(), options));
  const TensorDict weights = models::ModuleStateDict(*controller);
  if (weights_out != nullptr) *weights_out = weights;
  auto backbone = DrivingBackbone::Create(BackboneKind::kCarnet, Arch(), weights, "test");
  EXPECT_TRUE(backbone.ok()) << backbone.status();
  return std::move(*backbone);
}

// A tiny run: 40 agent steps, updates from step 10, an evaluation every 20
// steps (one 30-step episode), a checkpoint every 10.
DqnTrainingConfig TinyConfig() {
  const Json doc = Json::parse(R"({
    "seed": 3, "total_steps": 40, "checkpoint_period": 10, "strip_frames": 4,
    "eval": {"period": 20, "seeds": [11]},
    "env": {"max_steps": 30, "traffic_vehicles": 2},
    "dqn": {"learning_starts": 10, "batch_size": 8, "target_update_period": 10, "exploration_fraction": 0.5},
    "replay": {"capacity": 64}
  })");
  auto config = ParseDqnTrainingConfig(doc, "tiny");
  EXPECT_TRUE(config.ok()) << config.status();
  return *config;
}

std::string Read(const std::string& path) {
  auto text = ReadFile(path);
  EXPECT_TRUE(text.ok()) << text.status();
  return text.ok() ? *text : "";
}

TEST(DqnTrainingTest, ResumeEqualsUninterruptedAndTheBackboneStaysBitwiseTheSame) {
  SetTorchThreads(1);
  const DqnTrainingConfig config = TinyConfig();
  auto backbone = RandomCarnet();
  const std::string hash_before = TensorsHash(backbone->StateTensors());
  const std::vector<at::Tensor> before = [&] {
    std::vector<at::Tensor> copies;
    for (const at::Tensor& t : backbone->StateTensors()) copies.push_back(t.clone());
    return copies;
  }();

  DqnTrainingOptions options;
  options.backbone_source = {{"test", "random carnet"}};
  options.show_progress = false;
  options.out_dir = TestTempDir("uninterrupted");
  auto whole = TrainDqn(config, *backbone, options);
  ASSERT_TRUE(whole.ok()) << whole.status();
  EXPECT_EQ(whole->resumed_at_step, -1);

  options.out_dir = TestTempDir("interrupted");
  options.stop_after_step = 25;  // killed between the checkpoints at 20 and 30
  auto killed = TrainDqn(config, *backbone, options);
  ASSERT_EQ(killed.status().code(), absl::StatusCode::kAborted) << killed.status();
  options.stop_after_step = 0;
  auto resumed = TrainDqn(config, *backbone, options);
  ASSERT_TRUE(resumed.ok()) << resumed.status();
  EXPECT_EQ(resumed->resumed_at_step, 20);

  for (const char* file : {"result.json", "eval_curve.csv", "train_episodes.csv", "samples/evaluation/eval_episode.png",
                           "metrics.csv", "checkpoints/state.json", "reference_policies.json"}) {
    EXPECT_EQ(Read(TestTempDir("uninterrupted/") + file), Read(TestTempDir("interrupted/") + file)) << file;
  }
  // The run record holds the peak memory, which result.json must not.
  EXPECT_GT(Json::parse(Read(TestTempDir("interrupted/run.json")))["peak_rss_mib"].value("dqn", 0.0), 1.0);
  // The final agents (a torch archive's bytes carry per-process names, so
  // compare what they hold): both heads, counters and the replay buffer,
  // down to the next batch it samples.
  {
    std::vector<std::unique_ptr<DqnAgent>> agents;
    for (const char* dir : {"uninterrupted", "interrupted"}) {
      auto agent = DqnAgent::Create(config.dqn, MakeIdentityExtractor(128), {128}, 0);
      ASSERT_TRUE(agent.ok());
      ASSERT_TRUE((*agent)->Load(TestTempDir(dir) + "/checkpoints/agent_40.pt").ok());
      agents.push_back(std::move(*agent));
    }
    EXPECT_EQ(agents[0]->steps(), 40);
    EXPECT_EQ(agents[1]->steps(), 40);
    EXPECT_EQ(agents[0]->updates(), agents[1]->updates());
    const auto a = agents[0]->OnlineParameters(), b = agents[1]->OnlineParameters();
    for (size_t i = 0; i < a.size(); ++i) EXPECT_TRUE(torch::equal(a[i], b[i])) << "online " << i;
    const auto ta = agents[0]->TargetParameters(), tb = agents[1]->TargetParameters();
    for (size_t i = 0; i < ta.size(); ++i) EXPECT_TRUE(torch::equal(ta[i], tb[i])) << "target " << i;
    auto sa = agents[0]->replay().Sample(8, 0.5), sb = agents[1]->replay().Sample(8, 0.5);
    ASSERT_TRUE(sa.ok() && sb.ok());
    EXPECT_EQ(sa->indices, sb->indices);
    EXPECT_TRUE(torch::equal(sa->obs, sb->obs));
    EXPECT_TRUE(torch::equal(sa->weights, sb->weights));
    EXPECT_EQ(agents[0]->Act(sa->obs[0]), agents[1]->Act(sb->obs[0]));  // same exploration stream
  }
  const Json& r = whole->result;
  EXPECT_EQ(r.at("steps").get<int64_t>(), 40);
  EXPECT_EQ(r.at("updates").get<int64_t>(), 30);  // one per step after learning_starts
  EXPECT_EQ(r.at("curve").size(), 3u);            // steps 0, 20, 40
  EXPECT_EQ(r.at("curve")[2].at("agent_step").get<int64_t>(), 40);
  EXPECT_EQ(r.at("replay").at("size").get<int64_t>(), 40);
  EXPECT_EQ(r.at("replay").at("storage").get<std::string>(), "float16");
  // Two float16 arrays of 64 x 128 features, plus the scalar columns and trees.
  EXPECT_GE(r.at("replay").at("memory_bytes").get<int64_t>(), 2 * 64 * 128 * 2);
  EXPECT_LT(r.at("replay").at("memory_bytes").get<int64_t>(), 2 * 64 * 128 * 2 + 16384);
  const Json& final_eval = r.at("final_eval");
  double sum = 0;
  for (const char* term : {"collision", "speed", "fast", "out", "steer", "lateral", "constant"}) {
    sum += final_eval.at("mean_terms").at(term).get<double>();
  }
  EXPECT_NEAR(sum, final_eval.at("mean_reward").get<double>(), 1e-9);
  EXPECT_GE(final_eval.at("mean_length").get<double>(), 1.0);
  EXPECT_LE(final_eval.at("mean_length").get<double>(), 30.0);
  EXPECT_TRUE(r.at("seeds").contains("agent/exploration"));

  // The frozen backbone: bitwise what it was, through three runs.
  EXPECT_EQ(TensorsHash(backbone->StateTensors()), hash_before);
  const std::vector<at::Tensor> after = backbone->StateTensors();
  ASSERT_EQ(after.size(), before.size());
  for (size_t i = 0; i < after.size(); ++i) EXPECT_TRUE(torch::equal(after[i], before[i])) << i;
  EXPECT_TRUE(r.at("backbone_unchanged").get<bool>());

  // A finished run is read back, not trained again.
  auto again = TrainDqn(config, *backbone, options);
  ASSERT_TRUE(again.ok());
  EXPECT_TRUE(again->already_finished);
  EXPECT_EQ(again->result, resumed->result);
  // Another config in the same directory is refused.
  DqnTrainingConfig other = config;
  other.resolved["seed"] = 4;
  EXPECT_EQ(TrainDqn(other, *backbone, options).status().code(), absl::StatusCode::kFailedPrecondition);
}

// The evaluation episodes are the env seeds of the config alone: runs with
// other run seeds and other backbones (other variants) evaluate the same
// episodes, which the reference drivers, deterministic on the env, show
// bitwise; only the random driver follows the run seed.
TEST(DqnTrainingTest, EveryRunEvaluatesTheSameEpisodes) {
  SetTorchThreads(1);
  DqnTrainingConfig a = TinyConfig();
  DqnTrainingConfig b = TinyConfig();
  b.seed = 4;
  b.resolved["seed"] = 4;
  auto backbone_a = RandomCarnet();
  auto backbone_b = RandomCarnet(nullptr, 12);
  ASSERT_NE(TensorsHash(backbone_a->StateTensors()), TensorsHash(backbone_b->StateTensors()));
  DqnTrainingOptions options;
  options.backbone_source = {{"test", "random carnet"}};
  options.show_progress = false;
  options.out_dir = TestTempDir("episodes_a");
  auto run_a = TrainDqn(a, *backbone_a, options);
  ASSERT_TRUE(run_a.ok()) << run_a.status();
  options.out_dir = TestTempDir("episodes_b");
  auto run_b = TrainDqn(b, *backbone_b, options);
  ASSERT_TRUE(run_b.ok()) << run_b.status();
  for (const auto* run : {&*run_a, &*run_b}) {
    EXPECT_EQ(run->result.at("files").at("reference_policies"), "reference_policies.json");
    for (const Json& eval : run->result.at("curve")) {
      std::vector<uint64_t> seeds;
      for (const Json& e : eval.at("episodes")) seeds.push_back(e.at("seed").get<uint64_t>());
      EXPECT_EQ(seeds, a.eval_seeds);
    }
  }
  const Json refs_a = Json::parse(Read(TestTempDir("episodes_a/reference_policies.json")));
  const Json refs_b = Json::parse(Read(TestTempDir("episodes_b/reference_policies.json")));
  ASSERT_EQ(refs_a.at("rows").size(), 3u);
  ASSERT_EQ(refs_b.at("rows").size(), 3u);
  EXPECT_EQ(refs_a.at("rows")[0].at("id"), "autopilot");
  EXPECT_EQ(refs_a.at("rows")[0], refs_b.at("rows")[0]);  // autopilot
  EXPECT_EQ(refs_a.at("rows")[1], refs_b.at("rows")[1]);  // autopilot through the action classes
  EXPECT_EQ(refs_a.at("rows")[2].at("id"), "random");
  EXPECT_NE(refs_a.at("rows")[2].at("seed"), refs_b.at("rows")[2].at("seed"));
  EXPECT_EQ(refs_a.at("rows")[2].at("seed"), run_a->result.at("seeds").at("reference/random"));
}

TEST(DqnTrainingTest, ADamagedStateJsonIsDataLossNamingTheFile) {
  SetTorchThreads(1);
  const DqnTrainingConfig config = TinyConfig();
  auto backbone = RandomCarnet();
  DqnTrainingOptions options;
  options.backbone_source = {{"test", "random carnet"}};
  options.show_progress = false;
  options.out_dir = TestTempDir("damaged_state");
  options.stop_after_step = 15;  // a checkpoint at step 10
  ASSERT_EQ(TrainDqn(config, *backbone, options).status().code(), absl::StatusCode::kAborted);
  options.stop_after_step = 0;
  const std::string state = options.out_dir + "/checkpoints/state.json";
  const std::string saved = Read(state);
  ASSERT_FALSE(saved.empty());
  // Cut in half, emptied, a field of the wrong type, a field missing.
  Json wrong_type = Json::parse(saved);
  wrong_type["step"] = "ten";
  Json missing = Json::parse(saved);
  missing.erase("episode_actions");
  for (const std::string& damaged : {saved.substr(0, saved.size() / 2), std::string(), wrong_type.dump(),
                                     missing.dump()}) {
    ASSERT_TRUE(WriteFileAtomically(state, damaged).ok());
    const auto resumed = TrainDqn(config, *backbone, options);
    ASSERT_EQ(resumed.status().code(), absl::StatusCode::kDataLoss) << damaged.substr(0, 80) << ": " << resumed.status();
    EXPECT_NE(resumed.status().message().find(state), std::string::npos) << resumed.status();
  }
  // Put back, the run resumes and finishes.
  ASSERT_TRUE(WriteFileAtomically(state, saved).ok());
  const auto resumed = TrainDqn(config, *backbone, options);
  ASSERT_TRUE(resumed.ok()) << resumed.status();
  EXPECT_EQ(resumed->resumed_at_step, 10);
}

TEST(DqnTrainingTest, WarmStartedHeadIsTheImitationHead) {
  SetTorchThreads(1);
  TensorDict weights;
  auto backbone = RandomCarnet(&weights);
  models::ImitationHead head(128, models::ControllerOptions());
  ASSERT_TRUE(models::LoadStateDict(*head, models::SubDict(weights, "imitation."), {}, "test").ok());
  DqnConfig config;
  auto agent = DqnAgent::Create(config, MakeIdentityExtractor(128), {128}, 1);
  ASSERT_TRUE(agent.ok());
  ASSERT_TRUE((*agent)->WarmStartHead(backbone->imitation_head()).ok());
  const at::Tensor features = torch::randn({6, 128});
  torch::NoGradGuard no_grad;
  EXPECT_TRUE(torch::equal((*agent)->QValues(features), head->forward(features)));
}

}  // namespace
}  // namespace carnet::rl
