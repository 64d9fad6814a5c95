#include "models/carnet.h"

#include <torch/nn.h>
#include <torch/utils.h>

#include "core/torch_runtime.h"
#include "gtest/gtest.h"
#include "models/testing.h"
#include "models/state_dict.h"

namespace carnet::models {
namespace {

Architecture Arch(const std::string& name) { return *BuiltinArchitecture(name); }

int64_t GruParameters(int64_t input, int64_t hidden) { return 3 * (hidden * (input + hidden) + 2 * hidden); }

class GoldenCarnet : public ::testing::TestWithParam<RecurrentKind> {};

TEST_P(GoldenCarnet, MatchesReference) {
  const bool gru = GetParam() == RecurrentKind::kGru;
  const std::string name = gru ? "carnet_gru_128" : "carnet_lstm_128";
  TensorDict golden = LoadGolden(name);
  CarnetOptions options;
  options.recurrent = GetParam();
  Carnet model(Arch("ae_256_128"), options);
  const int64_t expected = gru ? 395847 : 428871;  // SPEC 1.3
  EXPECT_EQ(CountParameters(*model), expected);
  EXPECT_EQ(golden.at("num_params").item<int64_t>(), expected);
  const absl::Status loaded = LoadStateDict(*model, SubDict(golden, "param."), ReferenceNameRules(), name);
  ASSERT_TRUE(loaded.ok()) << loaded;
  torch::NoGradGuard no_grad;
  model->eval();
  const CarnetOutput out = model->forward(golden.at("input"));
  EXPECT_LT(MaxAbsDiff(out.latents, golden.at("latents")), kLatentTolerance);
  EXPECT_LT(MaxAbsDiff(out.pred_latents, golden.at("pred_latents")), kLatentTolerance);
  EXPECT_LT(MaxAbsDiff(out.recon_images, golden.at("recon_images")), kImageTolerance);
  EXPECT_LT(MaxAbsDiff(out.pred_images, golden.at("pred_images")), kImageTolerance);
  // The latent-only path gives the same latents.
  const CarnetOutput latents_only = model->PredictLatents(golden.at("input"));
  EXPECT_TRUE(torch::equal(latents_only.pred_latents, out.pred_latents));
  EXPECT_FALSE(latents_only.pred_images.defined());
}

INSTANTIATE_TEST_SUITE_P(Recurrent, GoldenCarnet, ::testing::Values(RecurrentKind::kGru, RecurrentKind::kLstm));

TEST(Carnet, SensorFusionShapesAndCount) {
  CarnetOptions options;
  options.num_sensors = 4;
  Carnet model(Arch("ae_64_128"), options);
  const int64_t ae = CountParameters(*Autoencoder(Arch("ae_64_128")));
  // W_s Linear(4,4), GRU(132,132), sensor head Linear(4,4).
  EXPECT_EQ(CountParameters(*model), ae + 20 + GruParameters(132, 132) + 20);
  const TensorDict state = ModuleStateDict(*model);
  EXPECT_EQ(state.at("rnn.weight_ih_l0").sizes(), (std::vector<int64_t>{396, 132}));
  EXPECT_TRUE(state.count("sensor_encoder.weight"));
  EXPECT_TRUE(state.count("sensor_head.bias"));
  torch::NoGradGuard no_grad;
  const CarnetOutput out = model->forward(torch::rand({2, 5, 1, 64, 64}), torch::rand({2, 5, 4}));
  EXPECT_EQ(out.pred_latents.sizes(), (std::vector<int64_t>{2, 4, 128}));
  EXPECT_EQ(out.pred_sensors.sizes(), (std::vector<int64_t>{2, 4, 4}));
  EXPECT_EQ(out.pred_images.sizes(), (std::vector<int64_t>{2, 4, 1, 64, 64}));
}

TEST(Carnet, HiddenStateStartsAtFrameZero) {
  // With a GRU whose update gate is forced shut (z = 1), h_t = h_{t-1}: every
  // prediction equals the latent of frame 0, which proves h0 = latents[:, 0].
  Carnet model(Arch("ae_64_64"));
  {
    torch::NoGradGuard no_grad;
    auto params = model->named_parameters();
    params["rnn.weight_ih_l0"].zero_();
    params["rnn.weight_hh_l0"].zero_();
    params["rnn.bias_ih_l0"].zero_();
    params["rnn.bias_hh_l0"].zero_();
    params["rnn.bias_ih_l0"].index_put_({torch::indexing::Slice(64, 128)}, 100.0);  // z gate
  }
  torch::NoGradGuard no_grad;
  model->eval();
  const CarnetOutput out = model->PredictLatents(torch::rand({2, 5, 1, 64, 64}));
  for (int t = 0; t < 4; ++t) {
    EXPECT_LT(MaxAbsDiff(out.pred_latents.select(1, t), out.latents.select(1, 0)), 1e-6);
  }
}

TEST(Carnet, ActionConditioningWidensTheInputOnly) {
  CarnetOptions options;
  options.num_actions = 9;
  Carnet model(Arch("ae_64_64"), options);
  EXPECT_EQ(ModuleStateDict(*model).at("rnn.weight_ih_l0").sizes(), (std::vector<int64_t>{192, 73}));
  torch::NoGradGuard no_grad;
  model->eval();
  const at::Tensor frames = torch::rand({1, 5, 1, 64, 64});
  const at::Tensor left = torch::nn::functional::one_hot(torch::full({1, 4}, 2, torch::kLong), 9);
  const at::Tensor right = torch::nn::functional::one_hot(torch::full({1, 4}, 6, torch::kLong), 9);
  const CarnetOutput a = model->PredictLatents(frames, {}, left);
  const CarnetOutput b = model->PredictLatents(frames, {}, right);
  EXPECT_EQ(a.pred_latents.sizes(), (std::vector<int64_t>{1, 4, 64}));
  EXPECT_GT(MaxAbsDiff(a.pred_latents, b.pred_latents), 1e-4);  // the action matters
}

TEST(Carnet, SameSeedIsBitwiseEqual) {
  auto run = [] {
    SeedTorch(11);
    Carnet model(Arch("ae_64_64"), CarnetOptions{RecurrentKind::kLstm});
    const CarnetOutput out = model->forward(torch::rand({2, 5, 1, 64, 64}));
    (out.pred_images.sum() + out.pred_latents.sum()).backward();
    return std::make_pair(out.pred_images.detach(), model->named_parameters()["rnn.weight_hh_l0"].grad().clone());
  };
  const auto a = run();
  const auto b = run();
  EXPECT_TRUE(torch::equal(a.first, b.first));
  EXPECT_TRUE(torch::equal(a.second, b.second));
}

}  // namespace
}  // namespace carnet::models
