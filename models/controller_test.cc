#include "models/controller.h"

#include <torch/torch.h>

#include "gtest/gtest.h"
#include "models/testing.h"
#include "models/state_dict.h"

namespace carnet::models {
namespace {

ImitationController MakeController() {
  return ImitationController(Carnet(*BuiltinArchitecture("ae_256_128")));
}

TEST(ImitationController, MatchesReference) {
  TensorDict golden = LoadGolden("imitation_controller");
  ImitationController controller = MakeController();
  EXPECT_EQ(CountParameters(*controller), 58249);  // SPEC 1.4: the head only
  EXPECT_EQ(golden.at("num_params_trainable").item<int64_t>(), 58249);
  const absl::Status loaded =
      LoadStateDict(*controller, SubDict(golden, "param."), ReferenceNameRules(), "imitation_controller");
  ASSERT_TRUE(loaded.ok()) << loaded;
  controller->train();  // the backbone stays in eval mode anyway
  EXPECT_FALSE(controller->backbone()->is_training());
  at::Tensor logits;
  {
    torch::NoGradGuard no_grad;
    controller->eval();
    logits = controller->forward(golden.at("input"));
  }
  EXPECT_LT(MaxAbsDiff(logits, golden.at("logits")), kLatentTolerance);
}

TEST(ImitationController, OnlyTheHeadLearns) {
  ImitationController controller(Carnet(*BuiltinArchitecture("ae_64_64")));
  const auto before = ModuleStateDict(*controller->backbone());
  std::map<std::string, at::Tensor> frozen;
  for (const auto& [k, v] : before) frozen[k] = v.clone();
  torch::optim::SGD sgd(controller->parameters(), 0.1);
  controller->train();
  const at::Tensor frames = torch::rand({4, 5, 1, 64, 64});
  const at::Tensor labels = torch::tensor({0, 3, 8, 3}, torch::kLong);
  const at::Tensor loss = ImitationLoss(controller->forward(frames), labels);
  loss.backward();
  sgd.step();
  for (const auto& [k, v] : ModuleStateDict(*controller->backbone())) {
    EXPECT_TRUE(torch::equal(v, frozen.at(k))) << k;  // also BN running stats: eval mode
  }
  EXPECT_EQ(CountParameters(*controller), 128 * 128 + 128 + 128 * 128 + 128 + 128 * 64 + 64 + 64 * 9 + 9);
}

TEST(ImitationController, EachInputIsItsLatentsComputedIndependently) {
  torch::manual_seed(5);
  ImitationController controller(Carnet(*BuiltinArchitecture("ae_64_64")));
  const at::Tensor frames = torch::rand({3, 5, 1, 64, 64});
  // Independently: each frame through the (eval-mode) encoder alone, and the
  // GRU's predictions from the whole window's forward pass.
  torch::NoGradGuard no_grad;
  Autoencoder& encoder = controller->backbone()->autoencoder();
  const at::Tensor z2 = encoder->Encode(frames.select(1, 2).contiguous());
  const at::Tensor z3 = encoder->Encode(frames.select(1, 3).contiguous());
  const at::Tensor pred = controller->backbone()->forward(frames).pred_latents;  // l(1|0) .. l(4|3)
  const at::Tensor l32 = pred.select(1, 2), l43 = pred.select(1, 3);
  auto close = [](const at::Tensor& a, const at::Tensor& b) { return torch::allclose(a, b, 1e-5, 1e-6); };
  const at::Tensor predictions = controller->Features(frames);
  ASSERT_EQ(predictions.sizes(), (std::vector<int64_t>{3, 128}));
  EXPECT_TRUE(close(predictions, torch::cat({l32, l43}, 1)));
  EXPECT_TRUE(close(controller->Features(frames, {}, {}, ControllerInput::kCodes), torch::cat({z2, z3}, 1)));
  EXPECT_TRUE(close(controller->Features(frames, {}, {}, ControllerInput::kCodeAndPrediction), torch::cat({z3, l43}, 1)));
  // The codes are not the predictions of the same frames.
  EXPECT_FALSE(torch::allclose(z3, l32, 1e-3, 1e-3));
}

TEST(ImitationLoss, ClassWeightsAreTheWeightedMean) {
  const at::Tensor logits = torch::tensor({{2.0f, 0.0f, -1.0f}, {0.5f, 0.5f, 0.0f}});
  const at::Tensor labels = torch::tensor({0, 2}, torch::kLong);
  const at::Tensor logp = torch::log_softmax(logits, 1);
  const double l0 = -logp[0][0].item<double>(), l1 = -logp[1][2].item<double>();
  EXPECT_NEAR(ImitationLoss(logits, labels).item<double>(), (l0 + l1) / 2, 1e-6);
  const at::Tensor w = torch::tensor({1.0f, 1.0f, 3.0f});
  EXPECT_NEAR(ImitationLoss(logits, labels, w).item<double>(), (l0 + 3 * l1) / 4, 1e-6);
}

}  // namespace
}  // namespace carnet::models
