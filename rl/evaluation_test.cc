#include "rl/evaluation.h"

#include <torch/types.h>

#include <gtest/gtest.h>

#include "core/testing.h"
#include "core/torch_runtime.h"
#include "envs/driving_env.h"
#include "envs/vehicle.h"
#include "models/carnet.h"
#include "models/state_dict.h"
#include "rl/driving_backbone.h"
#include "rl/observation_pipeline.h"

namespace carnet::rl {
namespace {

// A MuJoCo warning (e.g. a contact buffer overflow) fails the binary.
const auto* const kNoMujocoWarnings = ::testing::AddGlobalTestEnvironment(new FailOnMujocoWarnings);

// The protocol's numbers against stepping the simulator by hand with the
// same fixed policy: per-episode sums of every term, lengths, route
// completion, and their means.
TEST(EvaluationTest, EpisodeSumsAndMeansMatchSteppingByHand) {
  SetTorchThreads(1);
  SeedTorch(3);
  const models::Architecture arch = *models::LoadArchitecture("ae_64_64");
  models::CarnetOptions options;
  options.num_sensors = 4;
  auto backbone = DrivingBackbone::Create(BackboneKind::kCarnet, arch,
                                          models::ModuleStateDict(*models::Carnet(arch, options)), "random");
  ASSERT_TRUE(backbone.ok()) << backbone.status();
  envs::EnvConfig config;
  config.width = config.height = 64;
  config.max_steps = 40;
  auto env = envs::DrivingEnv::Create(config);
  ASSERT_TRUE(env.ok()) << env.status();
  auto pipeline = ObservationPipeline::Create(**env, backbone->get(), FrameWindowConfig());
  ASSERT_TRUE(pipeline.ok());

  // Full throttle, steering a little left: leaves the lane or hits the limit.
  int calls = 0;
  const Policy policy = [&](const at::Tensor& features) {
    EXPECT_EQ(features.numel(), 128);
    ++calls;
    return int64_t{6};
  };
  std::vector<std::vector<uint8_t>> frames;
  auto summary = Evaluate(**env, **pipeline, policy, {3, 4}, 77, &frames);
  ASSERT_TRUE(summary.ok()) << summary.status();
  EXPECT_EQ(summary->agent_step, 77);
  ASSERT_EQ(summary->episodes.size(), 2u);
  EXPECT_EQ(calls, summary->episodes[0].length + summary->episodes[1].length);
  EXPECT_EQ(frames.size(), static_cast<size_t>(summary->episodes[0].length + 1));

  double mean_total = 0, mean_speed = 0, mean_length = 0;
  for (const EpisodeStats& e : summary->episodes) {
    auto obs = (*env)->Reset(e.seed);
    ASSERT_TRUE(obs.ok());
    envs::RewardTerms sum;
    sum.constant = 0;
    int64_t length = 0;
    std::string reason;
    while (true) {
      auto step = (*env)->Step(envs::ActionToControls(6));
      ASSERT_TRUE(step.ok());
      sum.total += step->info.reward.total;
      sum.speed += step->info.reward.speed;
      sum.collision += step->info.reward.collision;
      sum.out += step->info.reward.out;
      sum.steer += step->info.reward.steer;
      sum.lateral += step->info.reward.lateral;
      sum.constant += step->info.reward.constant;
      ++length;
      if (step->done) {
        reason = step->info.done_reason;
        break;
      }
    }
    EXPECT_EQ(e.length, length) << e.seed;
    EXPECT_EQ(e.done_reason, reason);
    EXPECT_DOUBLE_EQ(e.reward.total, sum.total);
    EXPECT_DOUBLE_EQ(e.reward.speed, sum.speed);
    EXPECT_DOUBLE_EQ(e.reward.out, sum.out);
    EXPECT_DOUBLE_EQ(e.reward.steer, sum.steer);
    EXPECT_DOUBLE_EQ(e.reward.lateral, sum.lateral);
    EXPECT_NEAR(e.reward.constant, -0.1 * length, 1e-9);
    EXPECT_NEAR(e.reward.total, e.reward.collision + e.reward.speed + e.reward.fast + e.reward.out + e.reward.steer +
                                    e.reward.lateral + e.reward.constant,
                1e-9);
    const double completion = reason == "goal" ? 1.0 : (*env)->route_progress() / (*env)->route_length();
    EXPECT_DOUBLE_EQ(e.route_completion, completion);
    EXPECT_GT(e.route_completion, 0.0);  // it drove forward
    EXPECT_LT(e.route_completion, 1.0);
    mean_total += sum.total / 2;
    mean_speed += sum.speed / 2;
    mean_length += length / 2.0;
  }
  EXPECT_NEAR(summary->mean.total, mean_total, 1e-9);
  EXPECT_NEAR(summary->mean.speed, mean_speed, 1e-9);
  EXPECT_DOUBLE_EQ(summary->mean_length, mean_length);
  const nlohmann::json j = EvalSummaryJson(*summary);
  EXPECT_DOUBLE_EQ(j.at("mean_reward").get<double>(), summary->mean.total);
  EXPECT_EQ(j.at("episodes").size(), 2u);
  EXPECT_FALSE(Evaluate(**env, **pipeline, policy, {}, 0).ok());  // no seeds: an error
}

// A backbone-free driver goes through the same accounting: the autopilot's
// episodes against stepping it by hand, and it drives better than a fixed
// full-throttle-left action does.
TEST(EvaluationTest, ControlPolicyEpisodesMatchSteppingByHand) {
  envs::EnvConfig config;
  config.width = config.height = 64;
  config.max_steps = 60;
  config.render = false;
  auto env = envs::DrivingEnv::Create(config);
  ASSERT_TRUE(env.ok()) << env.status();
  const ControlPolicy autopilot = [](const envs::DrivingEnv& e) { return e.AutopilotControls(); };
  auto summary = EvaluateControls(**env, autopilot, {5, 6});
  ASSERT_TRUE(summary.ok()) << summary.status();
  ASSERT_EQ(summary->episodes.size(), 2u);
  double mean_total = 0;
  for (const EpisodeStats& e : summary->episodes) {
    ASSERT_TRUE((*env)->Reset(e.seed).ok());
    double total = 0;
    int64_t length = 0;
    while (true) {
      auto step = (*env)->Step((*env)->AutopilotControls());
      ASSERT_TRUE(step.ok());
      total += step->info.reward.total;
      ++length;
      if (step->done) break;
    }
    EXPECT_EQ(e.length, length);
    EXPECT_DOUBLE_EQ(e.reward.total, total);
    mean_total += total / 2;
  }
  EXPECT_DOUBLE_EQ(summary->mean.total, mean_total);
  const ControlPolicy fixed = [](const envs::DrivingEnv&) { return envs::ActionToControls(6); };
  auto worse = EvaluateControls(**env, fixed, {5, 6});
  ASSERT_TRUE(worse.ok());
  EXPECT_GT(summary->mean.total, worse->mean.total);
  EXPECT_FALSE(EvaluateControls(**env, autopilot, {}).ok());
}

}  // namespace
}  // namespace carnet::rl
