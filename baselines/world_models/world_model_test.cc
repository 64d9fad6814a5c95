#include "baselines/world_models/world_model.h"

#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include <cmath>
#include <iostream>

#include "models/freeze.h"
#include "baselines/world_models/testing.h"
#include "core/torch_runtime.h"
#include "gtest/gtest.h"
#include "models/state_dict.h"

namespace carnet::world_models {
namespace {

using models::FreezePrefixes;
using models::Freeze;
using models::IsFrozen;
using models::TrainableParameters;

WorldModelOptions TinyOptions() {
  WorldModelOptions options;
  options.rnn_hidden = 32;
  options.controller = {.hidden = {16, 16, 8}, .num_actions = 3};
  return options;
}

// Deep copies of every parameter and buffer under `prefix`.
TensorDict Snapshot(WorldModel& model, const std::string& prefix) {
  TensorDict out;
  for (const auto& [name, tensor] : models::ModuleStateDict(*model)) {
    if (name.rfind(prefix, 0) == 0) out[name] = tensor.detach().clone();
  }
  return out;
}

bool BitwiseEqual(const TensorDict& a, const TensorDict& b) {
  if (a.size() != b.size()) return false;
  for (const auto& [name, tensor] : a) {
    if (!b.count(name) || !torch::equal(tensor, b.at(name))) return false;
  }
  return true;
}

struct Trained {
  TensorDict after_vae, after_rnn, after_controller;
  int64_t correct = 0;
  double rnn_initial = 0, rnn_final = 0;
};

// The three stages in order, each with Adam over the trainable parameters
// only, as the training engine runs them.
Trained TrainAllStages(uint64_t seed, int rnn_steps = 20) {
  SetTorchThreads(1);  // tiny ops: threading only costs here
  SeedTorch(seed);
  WorldModel model(TinyArchitecture(), TinyOptions());
  at::Generator gen = at::detail::createCPUGenerator(seed + 1);
  const at::Tensor windows = TinyWindows(4, 4);
  const at::Tensor labels = torch::tensor({0, 1, 2, 0}, torch::kLong);
  Trained out;

  PrepareStage(*model, WorldModelStage::kVae);
  VaeLossOptions vae_options;
  vae_options.reconstruction = ReconstructionLoss::kMse;
  vae_options.kl_weight = 1e-3;
  {
    torch::optim::Adam opt(TrainableParameters(*model), torch::optim::AdamOptions(3e-3).weight_decay(1e-4));
    for (int i = 0; i < 20; ++i) {
      opt.zero_grad();
      VaeBatchLoss(model->vae(), windows.flatten(0, 1), vae_options, gen).total.backward();
      opt.step();
    }
  }
  out.after_vae = Snapshot(model, "");

  PrepareStage(*model, WorldModelStage::kMdnRnn);
  EXPECT_EQ(TrainableParameters(*model).size(), model->mdn_rnn()->parameters().size());
  {
    torch::optim::Adam opt(TrainableParameters(*model), torch::optim::AdamOptions(3e-3).weight_decay(1e-4));
    for (int i = 0; i < rnn_steps; ++i) {
      opt.zero_grad();
      auto loss = MdnRnnBatchLoss(*model, windows, {}, gen);
      EXPECT_TRUE(loss.ok()) << loss.status();
      if (i == 0) out.rnn_initial = loss->item<double>();
      out.rnn_final = loss->item<double>();
      loss->backward();
      opt.step();
    }
  }
  out.after_rnn = Snapshot(model, "");

  PrepareStage(*model, WorldModelStage::kController);
  EXPECT_TRUE(IsFrozen(*model->vae()) && IsFrozen(*model->mdn_rnn()));
  {
    torch::optim::Adam opt(TrainableParameters(*model), torch::optim::AdamOptions(1e-2).weight_decay(1e-6));
    for (int i = 0; i < 300; ++i) {
      opt.zero_grad();
      auto batch = ControllerBatchLoss(*model, windows, {}, labels);
      EXPECT_TRUE(batch.ok()) << batch.status();
      batch->loss.backward();
      opt.step();
    }
  }
  model->eval();
  auto final_batch = ControllerBatchLoss(*model, windows, {}, labels);
  EXPECT_TRUE(final_batch.ok());
  out.correct = final_batch->correct;
  out.after_controller = Snapshot(model, "");
  return out;
}

TensorDict Under(const TensorDict& all, const std::string& prefix) {
  TensorDict out;
  for (const auto& [name, t] : all) {
    if (name.rfind(prefix, 0) == 0) out[name] = t;
  }
  return out;
}

TEST(WorldModel, FrozenStagesStayBitwiseUnchangedWhileTheNextTrains) {
  const Trained t = TrainAllStages(17);
  // The MDN-RNN stage moved the MDN-RNN and nothing of the VAE (weights and BN statistics).
  EXPECT_TRUE(BitwiseEqual(Under(t.after_vae, "vae."), Under(t.after_rnn, "vae.")));
  EXPECT_FALSE(BitwiseEqual(Under(t.after_vae, "mdn_rnn."), Under(t.after_rnn, "mdn_rnn.")));
  // (Its NLL barely moves here: after 20 VAE steps the sampled targets are
  // mostly posterior noise. mdn_rnn_test checks that it learns.)
  EXPECT_TRUE(std::isfinite(t.rnn_final));
  // The controller stage moved the controller only.
  EXPECT_TRUE(BitwiseEqual(Under(t.after_rnn, "vae."), Under(t.after_controller, "vae.")));
  EXPECT_TRUE(BitwiseEqual(Under(t.after_rnn, "mdn_rnn."), Under(t.after_controller, "mdn_rnn.")));
  EXPECT_FALSE(BitwiseEqual(Under(t.after_rnn, "controller."), Under(t.after_controller, "controller.")));
  // And it fits its four windows' labels.
  EXPECT_EQ(t.correct, 4);
  std::cout << "mdn-rnn NLL " << t.rnn_initial << " -> " << t.rnn_final << "\n";
}

TEST(WorldModel, SameSeedSameResult) {
  const Trained a = TrainAllStages(23, 5);
  const Trained b = TrainAllStages(23, 5);
  EXPECT_TRUE(BitwiseEqual(a.after_vae, b.after_vae));
  EXPECT_TRUE(BitwiseEqual(a.after_rnn, b.after_rnn));
  EXPECT_TRUE(BitwiseEqual(a.after_controller, b.after_controller));
  EXPECT_EQ(a.rnn_final, b.rnn_final);
}

TEST(WorldModel, LaterStagesRefuseAnUnfrozenEarlierStage) {
  WorldModel model(TinyArchitecture(), TinyOptions());
  at::Generator gen = at::detail::createCPUGenerator(0);
  const at::Tensor windows = TinyWindows(2, 3);
  // Fresh model: nothing frozen.
  auto loss = MdnRnnBatchLoss(*model, windows, {}, gen);
  ASSERT_FALSE(loss.ok());
  EXPECT_EQ(loss.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(loss.status().message().find("the VAE"), std::string::npos) << loss.status();
  ASSERT_TRUE(FreezePrefixes(*model, FrozenPrefixes(WorldModelStage::kMdnRnn)).ok());
  EXPECT_TRUE(MdnRnnBatchLoss(*model, windows, {}, gen).ok());
  // Setting the whole model to train mode un-freezes BN: refused, not silently trained.
  model->train();
  loss = MdnRnnBatchLoss(*model, windows, {}, gen);
  ASSERT_FALSE(loss.ok());
  EXPECT_NE(loss.status().message().find("training mode"), std::string::npos) << loss.status();
  // The controller needs the MDN-RNN frozen too.
  ASSERT_TRUE(FreezePrefixes(*model, {"vae."}).ok());
  EXPECT_NE(ControllerFeatures(*model, windows, {}).status().message().find("MDN-RNN"), std::string::npos);
  // A prefix that names nothing is an error.
  const absl::Status bad = FreezePrefixes(*model, {"vea."});
  EXPECT_EQ(bad.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(bad.message().find("vea."), std::string::npos);
}

TEST(WorldModel, ControllerFeaturesAreTheLastSeenMeanAndTheStateAfterIt) {
  torch::manual_seed(4);
  WorldModelOptions options = TinyOptions();
  options.conditioning = 3;
  WorldModel model(TinyArchitecture(), options);
  Freeze(*model);
  const at::Tensor windows = TinyWindows(2, 4);
  const at::Tensor actions = torch::eye(3).index({torch::tensor({0, 1, 2, 2, 1, 0})}).view({2, 3, 3});
  auto features = ControllerFeatures(*model, windows, actions);
  ASSERT_TRUE(features.ok()) << features.status();
  ASSERT_EQ(features->sizes(), (std::vector<int64_t>{2, 16 + 32}));
  // z is the last seen frame's (T-2 = 2); the last frame (3) is the label's.
  const at::Tensor mu_seen = model->vae()->Encode(windows.select(1, 2)).mu;
  EXPECT_TRUE(torch::equal(features->slice(1, 0, 16), mu_seen));
  // Changing the label's frame changes nothing: neither z nor h sees it.
  at::Tensor label_frame = windows.clone();
  label_frame.select(1, 3).fill_(0.5);
  auto same = ControllerFeatures(*model, label_frame, actions);
  ASSERT_TRUE(same.ok());
  EXPECT_TRUE(torch::equal(*features, *same));
  // Changing the last seen frame changes both: h consumed it.
  at::Tensor seen_frame = windows.clone();
  seen_frame.select(1, 2).fill_(0.5);
  auto other = ControllerFeatures(*model, seen_frame, actions);
  ASSERT_TRUE(other.ok());
  EXPECT_FALSE(torch::equal(features->slice(1, 16), other->slice(1, 16)));
  EXPECT_FALSE(torch::equal(features->slice(1, 0, 16), other->slice(1, 0, 16)));
  // Conditioning enters h.
  auto reordered = ControllerFeatures(*model, windows, actions.flip({1}));
  ASSERT_TRUE(reordered.ok());
  EXPECT_FALSE(torch::equal(features->slice(1, 16), reordered->slice(1, 16)));
  // Wrong conditioning shape: an error naming the expected one.
  EXPECT_NE(ControllerFeatures(*model, windows, {}).status().message().find("(B, T-1, 3)"), std::string::npos);
}

TEST(WorldModel, KeepControllerInputZeroesExactlyTheDroppedPart) {
  // [z | h] with L = 2, H = 3: z = (1, 2), h = (3, 4, 5) in row 0, negated in row 1.
  const at::Tensor features = torch::tensor({{1.f, 2.f, 3.f, 4.f, 5.f}, {-1.f, -2.f, -3.f, -4.f, -5.f}});
  EXPECT_TRUE(torch::equal(KeepControllerInput(features, 2, ControllerInput::kZH), features));
  EXPECT_TRUE(torch::equal(KeepControllerInput(features, 2, ControllerInput::kZ),
                           torch::tensor({{1.f, 2.f, 0.f, 0.f, 0.f}, {-1.f, -2.f, 0.f, 0.f, 0.f}})));
  EXPECT_TRUE(torch::equal(KeepControllerInput(features, 2, ControllerInput::kH),
                           torch::tensor({{0.f, 0.f, 3.f, 4.f, 5.f}, {0.f, 0.f, -3.f, -4.f, -5.f}})));
  EXPECT_EQ(features[0][0].item<float>(), 1.f);  // the input is not changed in place
}

TEST(WorldModel, HasThePaperSizedParameterCount) {
  ASSERT_OK_AND_ASSIGN_WM(const models::Architecture arch, models::BuiltinArchitecture("ae_256_128"));
  WorldModel model(arch);
  // VAE 296,775 + 33,024; MDN-RNN 395,264 + 330,245; controller 384>128>128>64>9 = 74,633.
  EXPECT_EQ(models::CountParameters(*model->vae()), 329799);
  EXPECT_EQ(models::CountParameters(*model->mdn_rnn()), 725509);
  EXPECT_EQ(models::CountParameters(*model->controller()), 74633);
  EXPECT_EQ(model->feature_dim(), 384);
  EXPECT_EQ(models::CountParameters(*model), 329799 + 725509 + 74633);
  // The table rows; action conditioning (9) widens the LSTM input by 4 * 256 * 9.
  WorldModelOptions actions;
  actions.conditioning = 9;
  const std::vector<ParamRow> rows = WorldModelsParamRows(arch, actions, "wm");
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0].name, "wm.vae");
  EXPECT_EQ(rows[1].parameters, 725509 + 9216);
  EXPECT_EQ(rows[3].name, "wm");
  EXPECT_EQ(rows[3].parameters, 329799 + 725509 + 9216 + 74633);
}

}  // namespace
}  // namespace carnet::world_models
