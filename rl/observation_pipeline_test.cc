#include "rl/observation_pipeline.h"

#include <torch/types.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "absl/strings/str_cat.h"
#include "core/testing.h"
#include "models/freeze.h"
#include "baselines/world_models/world_model.h"
#include "core/torch_runtime.h"
#include "data/action_classes.h"
#include "data/dataset.h"
#include "data/dataset_writer.h"
#include "data/loader.h"
#include "data/model_input.h"
#include "data/windows.h"
#include "envs/driving_env.h"
#include "models/carnet.h"
#include "models/controller.h"
#include "models/state_dict.h"
#include "rl/driving_backbone.h"

namespace carnet::rl {
namespace {

// A MuJoCo warning (e.g. a contact buffer overflow) fails the binary.
const auto* const kNoMujocoWarnings = ::testing::AddGlobalTestEnvironment(new FailOnMujocoWarnings);

constexpr int kSide = 64;

models::Architecture Arch() { return *models::LoadArchitecture("ae_64_64"); }

struct Recorded {
  std::vector<std::vector<uint8_t>> frames;  // raw front frames per step
  std::vector<std::vector<float>> sensors;   // raw sensor vectors per step
  std::vector<int> actions;                  // action label recorded at each step
};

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

// The same recorded steps through the training path: written as a dataset
// (one log, the env's frames and sensor columns), served by data::Loader at
// the backbone's size and turned into model sensors by data::ModelSensors,
// as a training stage does. Steps before the episode (< 0) repeat its first
// step, as the pipeline pads. Actions are acting's own (one-hots of the
// pushed actions, zero where the step lies before the episode).
BackboneWindow TrainingPath(const envs::DrivingEnv& env, const Recorded& r, const std::vector<int>& steps,
                            const std::string& name) {
  const int source = env.config().width, t = static_cast<int>(steps.size());
  const std::string dir = TestTempDir(name);
  data::DatasetSchema schema;
  schema.width = schema.height = source;
  schema.cameras = {"front"};
  schema.sensors = env.sensor_names();
  auto writer = data::DatasetWriter::Create(dir, schema, data::Provenance{"simulator", "", 0});
  EXPECT_TRUE(writer.ok()) << writer.status();
  EXPECT_TRUE((*writer)->BeginLog("drive").ok());
  for (size_t i = 0; i < r.frames.size(); ++i) {
    data::StepFrames step;
    step.gray = {r.frames[i].data()};
    step.sensors = r.sensors[i];
    EXPECT_TRUE((*writer)->AddStep(step).ok());
  }
  EXPECT_TRUE((*writer)->EndLog().ok());
  EXPECT_TRUE((*writer)->Finish().ok());
  auto dataset = data::Dataset::Open(dir);
  EXPECT_TRUE(dataset.ok()) << dataset.status();
  std::vector<data::Window> frames;  // one single-frame sample per step, in order
  for (int s : steps) frames.push_back(data::Window{0, 0, std::max(0, s)});
  data::LoaderOptions options;
  options.batch_size = t;
  options.window = data::WindowSpec{1, 1};
  options.shuffle = false;
  options.drop_last = false;
  options.out_width = options.out_height = kSide;
  auto loader = data::Loader::Create(**dataset, frames, options);
  EXPECT_TRUE(loader.ok()) << loader.status();
  auto batch = (*loader)->Next();
  EXPECT_TRUE(batch.ok()) << batch.status();
  BackboneWindow w;
  w.frames = batch->frames.reshape({1, t, 1, kSide, kSide}).clone();
  w.sensors = data::ModelSensors(batch->sensors).reshape({1, t, data::kNumModelSensors});
  w.actions = torch::zeros({1, t - 1, data::kNumActionClasses});
  for (int i = 0; i + 1 < t; ++i) {
    if (steps[i] >= 0) w.actions[0][i][r.actions[steps[i]]] = 1.0f;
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
  const BackboneWindow expected = TrainingPath(*env_, r, {-2, 2, 6, 10, 14}, "carnet");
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
  const BackboneWindow expected = TrainingPath(*env_, r, {4, 8, 12, 16, 20}, "world_models");
  const BackboneWindow got = (*pipeline)->Window();
  EXPECT_TRUE(torch::equal(got.frames, expected.frames));
  EXPECT_TRUE(torch::equal(got.sensors, expected.sensors));
  EXPECT_TRUE(torch::equal(got.actions, expected.actions));
  EXPECT_EQ(got.actions.sum().item<float>(), 4.0f);

  models::Freeze(*model);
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

// Training and acting prepare the same steps bitwise alike, resizing
// included: 128x128 frames for a 64x64 backbone, every window of a drive.
TEST_F(ObservationPipelineTest, ActingPreparesStepsBitwiseAsTraining) {
  envs::EnvConfig config;
  config.width = config.height = 2 * kSide;
  auto env = envs::DrivingEnv::Create(config);
  ASSERT_TRUE(env.ok());
  models::CarnetOptions options;
  options.num_sensors = data::kNumModelSensors;
  auto backbone =
      DrivingBackbone::Create(BackboneKind::kCarnet, Arch(), models::ModuleStateDict(*models::Carnet(Arch(), options)), "t");
  ASSERT_TRUE(backbone.ok()) << backbone.status();
  EXPECT_TRUE((*backbone)->imitation_head().empty());  // a bare CARNet has none
  auto pipeline = ObservationPipeline::Create(**env, backbone->get(), FrameWindowConfig());
  ASSERT_TRUE(pipeline.ok());
  Recorded r;
  auto obs = (*env)->Reset(2);
  ASSERT_TRUE(obs.ok());
  ASSERT_TRUE((*pipeline)->Reset(*obs).ok());
  r.frames.push_back(obs->gray[0]);
  r.sensors.push_back(obs->sensors);
  std::vector<BackboneWindow> acted = {(*pipeline)->Window()};
  constexpr int kSteps = 24;
  for (int t = 0; t < kSteps; ++t) {
    r.actions.push_back(t % 9);
    auto step = (*env)->Step((*env)->AutopilotControls());
    ASSERT_TRUE(step.ok()) << step.status();
    ASSERT_FALSE(step->done);
    ASSERT_TRUE((*pipeline)->Push(t % 9, step->observation).ok());
    r.frames.push_back(step->observation.gray[0]);
    r.sensors.push_back(step->observation.sensors);
    acted.push_back((*pipeline)->Window());
  }
  int moving = 0;
  for (int step = 0; step <= kSteps; ++step) {
    std::vector<int> steps;
    for (int k = 4; k >= 0; --k) steps.push_back(step - 4 * k);
    const BackboneWindow trained = TrainingPath(**env, r, steps, absl::StrCat("resized_", step));
    EXPECT_TRUE(torch::equal(acted[step].frames, trained.frames)) << "step " << step;
    EXPECT_TRUE(torch::equal(acted[step].sensors, trained.sensors)) << "step " << step;
    EXPECT_TRUE(torch::equal(acted[step].actions, trained.actions)) << "step " << step;
    if (trained.sensors[0][4][3].item<float>() > 0) ++moving;
  }
  EXPECT_GT(moving, 10);  // speed / 23 is compared where it is not zero
}

// Features encodes each frame once and keeps its latent for the T windows
// it sits in; the result is what the whole window's frames give, up to the
// float16 rounding of the features (oneDNN may block a batch of one frame
// differently from a batch of T).
TEST(ObservationPipelineFeaturesTest, CachedLatentsGiveTheWholeWindowsFeatures) {
  envs::EnvConfig config;
  config.width = config.height = kSide;
  auto env = envs::DrivingEnv::Create(config);
  ASSERT_TRUE(env.ok());
  models::CarnetOptions carnet_options;
  carnet_options.num_sensors = data::kNumModelSensors;
  world_models::WorldModelOptions wm_options;
  wm_options.conditioning = data::kNumActionClasses;
  const std::vector<std::pair<BackboneKind, TensorDict>> backbones = {
      {BackboneKind::kCarnet, models::ModuleStateDict(*models::Carnet(Arch(), carnet_options))},
      {BackboneKind::kWorldModels, models::ModuleStateDict(*world_models::WorldModel(Arch(), wm_options))}};
  for (const auto& [kind, weights] : backbones) {
    auto backbone = DrivingBackbone::Create(kind, Arch(), weights, "t");
    ASSERT_TRUE(backbone.ok()) << backbone.status();
    auto pipeline = ObservationPipeline::Create(**env, backbone->get(), FrameWindowConfig());
    ASSERT_TRUE(pipeline.ok());
    auto obs = (*env)->Reset(3);
    ASSERT_TRUE(obs.ok());
    ASSERT_TRUE((*pipeline)->Reset(*obs).ok());
    int64_t equal = 0, total = 0;
    for (int t = 0; t <= 20; ++t) {
      if (t > 0) {
        auto step = (*env)->Step((*env)->AutopilotControls());
        ASSERT_TRUE(step.ok() && !step->done);
        ASSERT_TRUE((*pipeline)->Push(t % 9, step->observation).ok());
      }
      auto cached = (*pipeline)->Features();
      auto whole = (*backbone)->Features((*pipeline)->Window());
      ASSERT_TRUE(cached.ok() && whole.ok()) << cached.status() << whole.status();
      const at::Tensor expected = whole->squeeze(0).to(torch::kHalf).to(torch::kFloat);
      ASSERT_EQ(cached->sizes(), expected.sizes());
      EXPECT_TRUE(torch::allclose(*cached, expected, 2e-3, 1e-4))
          << BackboneKindName(kind) << " step " << t << ": max |diff| " << (*cached - expected).abs().max().item<float>();
      equal += cached->eq(expected).sum().item<int64_t>();
      total += cached->numel();
    }
    std::printf("%s: %lld of %lld features bitwise equal\n", BackboneKindName(kind).c_str(),
                static_cast<long long>(equal), static_cast<long long>(total));
  }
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
