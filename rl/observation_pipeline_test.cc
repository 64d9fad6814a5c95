#include "rl/observation_pipeline.h"

#include <torch/torch.h>

#include <algorithm>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "baselines/world_models/freeze.h"
#include "baselines/world_models/world_model.h"
#include "core/torch_runtime.h"
#include "envs/driving_env.h"
#include "models/carnet.h"
#include "models/controller.h"
#include "models/state_dict.h"
#include "rl/driving_backbone.h"

namespace carnet::rl {
namespace {

constexpr int kSide = 64;

models::Architecture Arch() { return *models::LoadArchitecture("ae_64_64"); }

struct Recorded {
  std::vector<std::vector<uint8_t>> frames;  // raw front frames per step
  std::vector<std::vector<float>> sensors;   // raw sensor vectors per step
  std::vector<int> actions;                  // action label recorded at each step
};

int SensorIndex(const envs::DrivingEnv& env, const std::string& name) {
  const auto& names = env.sensor_names();
  return static_cast<int>(std::find(names.begin(), names.end(), name) - names.begin());
}

// Drives `steps` steps on the autopilot (so the episode does not end),
// feeding `pipeline` arbitrary action labels, and records the raw inputs.
Recorded Drive(envs::DrivingEnv& env, ObservationPipeline& pipeline, int steps) {
  Recorded r;
  auto obs = env.Reset(5);
  EXPECT_TRUE(obs.ok()) << obs.status();
  EXPECT_TRUE(pipeline.Reset(*obs).ok());
  r.frames.push_back(obs->gray[0]);
  r.sensors.push_back(obs->sensors);
  for (int t = 0; t < steps; ++t) {
    const int action = (3 * t + 1) % 9;
    r.actions.push_back(action);
    auto step = env.Step(env.AutopilotControls());
    EXPECT_TRUE(step.ok()) << step.status();
    EXPECT_FALSE(step->done) << step->info.done_reason;
    EXPECT_TRUE(pipeline.Push(action, step->observation).ok());
    r.frames.push_back(step->observation.gray[0]);
    r.sensors.push_back(step->observation.sensors);
  }
  return r;
}

// The window the imitation data path would build for steps `steps` (frames
// / 255, sensors with speed / kSpeedScale, one-hots of the actions taken at
// the first T-1 of them, zero where the step lies before the episode).
BackboneWindow Expected(const envs::DrivingEnv& env, const Recorded& r, const std::vector<int>& steps) {
  const int t = static_cast<int>(steps.size());
  BackboneWindow w;
  w.frames = torch::zeros({1, t, 1, kSide, kSide});
  w.sensors = torch::zeros({1, t, 4});
  w.actions = torch::zeros({1, t - 1, 9});
  const int idx[4] = {SensorIndex(env, "throttle"), SensorIndex(env, "steer"), SensorIndex(env, "brake"),
                      SensorIndex(env, "speed")};
  for (int i = 0; i < t; ++i) {
    const int s = std::max(0, steps[i]);
    auto frame = torch::from_blob(const_cast<uint8_t*>(r.frames[s].data()), {kSide, kSide}, torch::kUInt8);
    w.frames[0][i][0] = frame.to(torch::kFloat) / 255.0f;
    for (int k = 0; k < 4; ++k) w.sensors[0][i][k] = r.sensors[s][idx[k]];
    w.sensors[0][i][3] = static_cast<float>(r.sensors[s][idx[3]] / models::kSpeedScale);
    if (i + 1 < t && steps[i] >= 0) w.actions[0][i][r.actions[steps[i]]] = 1.0f;
  }
  return w;
}

class ObservationPipelineTest : public ::testing::Test {
 protected:
  void SetUp() override {
    SetTorchThreads(1);
    SeedTorch(7);
    envs::EnvConfig config;
    config.width = config.height = kSide;
    auto env = envs::DrivingEnv::Create(config);
    ASSERT_TRUE(env.ok()) << env.status();
    env_ = std::move(*env);
  }
  std::unique_ptr<envs::DrivingEnv> env_;
};

TEST_F(ObservationPipelineTest, CarnetWindowAndFeaturesAreImitations) {
  models::CarnetOptions options;
  options.num_sensors = 4;
  models::ImitationController controller(models::Carnet(Arch(), options));
  const TensorDict weights = models::ModuleStateDict(*controller);
  auto backbone = DrivingBackbone::Create(BackboneKind::kCarnet, Arch(), weights, "test");
  ASSERT_TRUE(backbone.ok()) << backbone.status();
  EXPECT_EQ((*backbone)->feature_dim(), 128);
  auto pipeline = ObservationPipeline::Create(*env_, backbone->get(), FrameWindowConfig());
  ASSERT_TRUE(pipeline.ok()) << pipeline.status();
  const Recorded r = Drive(*env_, **pipeline, 14);

  // Step 14: frames at 14-16 (padded: the first step), 2, 6, 10, 14.
  const BackboneWindow expected = Expected(*env_, r, {-2, 2, 6, 10, 14});
  const BackboneWindow got = (*pipeline)->Window();
  EXPECT_TRUE(torch::equal(got.frames, expected.frames));
  EXPECT_TRUE(torch::equal(got.sensors, expected.sensors));
  EXPECT_TRUE(torch::equal(got.actions, expected.actions));
  EXPECT_EQ(got.actions.sum().item<float>(), 3.0f);  // the padded step has no action
  EXPECT_GT(expected.sensors[0][4][3].item<float>(), 0.0f);  // moving: speed / 23 is there

  const at::Tensor reference = controller->Features(expected.frames, expected.sensors);
  auto features = (*backbone)->Features(got);
  ASSERT_TRUE(features.ok()) << features.status();
  EXPECT_TRUE(torch::equal(*features, reference));
  auto stored = (*pipeline)->Features();
  ASSERT_TRUE(stored.ok());
  EXPECT_TRUE(torch::equal(*stored, reference.squeeze(0).to(torch::kHalf).to(torch::kFloat)));

  // The imitation head comes along, in the DQN head's order.
  const auto& head = (*backbone)->imitation_head();
  ASSERT_EQ(head.size(), 8u);
  EXPECT_TRUE(torch::equal(head[0], weights.at("imitation.fc.0.weight")));
  EXPECT_TRUE(torch::equal(head[7], weights.at("imitation.fc.6.bias")));
  EXPECT_EQ(head[6].size(0), 9);
}

TEST_F(ObservationPipelineTest, WorldModelsFeaturesAreControllerFeaturesOnActions) {
  world_models::WorldModelOptions options;
  options.conditioning = 9;
  world_models::WorldModel model(Arch(), options);
  const TensorDict weights = models::ModuleStateDict(*model);
  auto backbone = DrivingBackbone::Create(BackboneKind::kWorldModels, Arch(), weights, "test");
  ASSERT_TRUE(backbone.ok()) << backbone.status();
  EXPECT_EQ((*backbone)->feature_dim(), 64 + 256);
  auto pipeline = ObservationPipeline::Create(*env_, backbone->get(), FrameWindowConfig());
  ASSERT_TRUE(pipeline.ok());
  const Recorded r = Drive(*env_, **pipeline, 20);
  const BackboneWindow expected = Expected(*env_, r, {4, 8, 12, 16, 20});
  const BackboneWindow got = (*pipeline)->Window();
  EXPECT_TRUE(torch::equal(got.frames, expected.frames));
  EXPECT_TRUE(torch::equal(got.actions, expected.actions));
  EXPECT_EQ(got.actions.sum().item<float>(), 4.0f);

  world_models::Freeze(*model);
  auto reference = world_models::ControllerFeatures(*model, expected.frames, expected.actions);
  ASSERT_TRUE(reference.ok()) << reference.status();
  auto features = (*backbone)->Features(got);
  ASSERT_TRUE(features.ok()) << features.status();
  EXPECT_TRUE(torch::equal(*features, *reference));
  // The actions matter: other actions, other features.
  BackboneWindow other = got;
  other.actions = torch::roll(got.actions, 1, 2);
  EXPECT_FALSE(torch::equal(*(*backbone)->Features(other), *reference));
  EXPECT_EQ((*backbone)->imitation_head().size(), 8u);
}

TEST_F(ObservationPipelineTest, LargerFramesAreResizedAsTheLoaderDoes) {
  envs::EnvConfig config;
  config.width = config.height = 2 * kSide;
  auto env = envs::DrivingEnv::Create(config);
  ASSERT_TRUE(env.ok());
  models::CarnetOptions options;
  options.num_sensors = 4;
  auto backbone =
      DrivingBackbone::Create(BackboneKind::kCarnet, Arch(), models::ModuleStateDict(*models::Carnet(Arch(), options)), "t");
  ASSERT_TRUE(backbone.ok()) << backbone.status();
  EXPECT_TRUE((*backbone)->imitation_head().empty());  // a bare CARNet has none
  auto pipeline = ObservationPipeline::Create(**env, backbone->get(), FrameWindowConfig());
  ASSERT_TRUE(pipeline.ok());
  auto obs = (*env)->Reset(2);
  ASSERT_TRUE(obs.ok());
  ASSERT_TRUE((*pipeline)->Reset(*obs).ok());
  cv::Mat source(2 * kSide, 2 * kSide, CV_8UC1, obs->gray[0].data()), small;
  cv::resize(source, small, cv::Size(kSide, kSide), 0, 0, cv::INTER_AREA);
  const at::Tensor expected =
      torch::from_blob(small.data, {kSide, kSide}, torch::kUInt8).to(torch::kFloat) / 255.0f;
  const BackboneWindow w = (*pipeline)->Window();
  for (int i = 0; i < 5; ++i) EXPECT_TRUE(torch::equal(w.frames[0][i][0], expected)) << i;
}

TEST(DrivingBackboneTest, WrongWeightsAreRefusedNamingTheOrigin) {
  world_models::WorldModel model(Arch(), world_models::WorldModelOptions());  // no conditioning: wrong MDN-RNN input
  auto backbone = DrivingBackbone::Create(BackboneKind::kWorldModels, Arch(), models::ModuleStateDict(*model), "run7");
  ASSERT_FALSE(backbone.ok());
  EXPECT_NE(backbone.status().message().find("run7"), std::string::npos) << backbone.status();
  EXPECT_FALSE(ParseBackboneKind("vae").ok());
}

}  // namespace
}  // namespace carnet::rl
