#include "models/carnet_loss.h"

#include <torch/torch.h>

#include "core/torch_runtime.h"
#include "gtest/gtest.h"
#include "models/testing.h"
#include "models/state_dict.h"

namespace carnet::models {
namespace {

using torch::indexing::Slice;

class GoldenCarnetLoss : public ::testing::TestWithParam<RecurrentKind> {};

TEST_P(GoldenCarnetLoss, MatchesReferenceForm) {
  const std::string name = GetParam() == RecurrentKind::kGru ? "carnet_gru_128" : "carnet_lstm_128";
  TensorDict golden = LoadGolden(name);
  Carnet model(*BuiltinArchitecture("ae_256_128"), CarnetOptions{GetParam()});
  ASSERT_TRUE(LoadStateDict(*model, SubDict(golden, "param."), ReferenceNameRules(), name).ok());
  torch::NoGradGuard no_grad;
  model->eval();
  const at::Tensor frames = golden.at("input");
  const CarnetLosses l = CarnetLoss(model->forward(frames), frames);
  EXPECT_LT(MaxAbsDiff(l.ae, golden.at("loss_ae")), kLatentTolerance);
  EXPECT_LT(MaxAbsDiff(l.pred, golden.at("loss_pred")), kLatentTolerance);
  EXPECT_LT(MaxAbsDiff(l.latent, golden.at("loss_latent")), kLatentTolerance);
  EXPECT_LT(MaxAbsDiff(l.total, golden.at("loss_total")), kLatentTolerance);
  EXPECT_FALSE(l.sensors.defined());
}

INSTANTIATE_TEST_SUITE_P(Recurrent, GoldenCarnetLoss, ::testing::Values(RecurrentKind::kGru, RecurrentKind::kLstm));

// Hand-made outputs: the terms and both forms follow SPEC 1.3's formulas.
TEST(CarnetLoss, FormsAndSensorTerm) {
  torch::manual_seed(5);
  const at::Tensor frames = torch::rand({2, 3, 1, 64, 64});
  const at::Tensor sensors = torch::rand({2, 3, 4});
  CarnetOutput out;
  out.latents = torch::rand({2, 3, 8});
  out.pred_latents = out.latents.index({Slice(), Slice(1, 3)}) + 0.5;  // |d| < 1: quadratic branch
  out.recon_images = frames.flatten(0, 1);                             // perfect: L_ae = 0
  out.pred_images = torch::rand({2, 2, 1, 64, 64});
  out.pred_sensors = sensors.index({Slice(), Slice(1, 3)}) + 2.0;      // |d| >= 1: linear branch
  CarnetLossOptions options;
  options.ms_ssim.levels = 3;
  const CarnetLosses ref = CarnetLoss(out, frames, sensors, options);
  EXPECT_NEAR(ref.ae.item<double>(), 0.0, 1e-6);
  EXPECT_NEAR(ref.latent.item<double>(), 8 * 0.5 * 0.25, 1e-6);  // per prediction: 8 dims x 0.125
  EXPECT_NEAR(ref.sensors.item<double>(), 4 * 1.5, 1e-5);        // per prediction: 4 dims x (2 - 0.5)
  EXPECT_GT(ref.pred.item<double>(), 0.5);
  EXPECT_NEAR(ref.total.item<double>(),
              (ref.ae + ref.pred).item<double>() / 2 + ref.latent.item<double>() + ref.sensors.item<double>(), 1e-6);
  options.form = CarnetLossForm::kPaper;
  const CarnetLosses paper = CarnetLoss(out, frames, sensors, options);
  EXPECT_NEAR(paper.total.item<double>(),
              (ref.ae + ref.pred + ref.latent + ref.sensors).item<double>(), 1e-6);
  options.form = CarnetLossForm::kReference;
  options.image_loss = ImageLoss::kMse;
  const CarnetLosses mse = CarnetLoss(out, frames, sensors, options);
  EXPECT_NEAR(mse.ae.item<double>(), 0.0, 1e-9);
  const at::Tensor next = frames.index({Slice(), Slice(1, 3)});
  EXPECT_NEAR(mse.pred.item<double>(), (out.pred_images - next).pow(2).mean().item<double>(), 1e-7);
  EXPECT_NEAR(mse.total.item<double>(), mse.pred.item<double>() / 2 + ref.latent.item<double>() + ref.sensors.item<double>(),
              1e-6);
}

// Windows of a bright square moving 4 px per frame over a gradient.
at::Tensor MovingSquares(int64_t windows, int64_t size) {
  at::Tensor frames = torch::linspace(0.1, 0.4, size).view({1, 1, 1, 1, size}).repeat({windows, 5, 1, size, 1});
  for (int64_t w = 0; w < windows; ++w) {
    for (int64_t t = 0; t < 5; ++t) {
      const int64_t x = 8 + 4 * t + 10 * w, y = 16 + 6 * w;
      frames.index_put_({w, t, 0, Slice(y, y + 16), Slice(x, x + 16)}, 0.9);
    }
  }
  return frames;
}

// 50 Adam steps on two 64x64 windows: from MS-SSIM losses of ~0.95 (and a
// latent term of ~14) to below 0.32 on every image term and the total.
TEST(CarnetLoss, TinyCarnetOverfits) {
  // One thread: a convergence check, fastest on a busy 2-core machine.
  SetTorchThreads(1);
  SeedTorch(1);
  Carnet model(*BuiltinArchitecture("ae_64_64"));
  const at::Tensor frames = MovingSquares(2, 64);
  CarnetLossOptions options;
  options.ms_ssim.levels = 3;
  torch::optim::Adam adam(model->parameters(), torch::optim::AdamOptions(3e-3));
  model->train();
  CarnetLosses first, last;
  constexpr int kSteps = 50;
  for (int step = 0; step < kSteps; ++step) {
    adam.zero_grad();
    const CarnetLosses l = CarnetLoss(model->forward(frames), frames, {}, options);
    l.total.backward();
    adam.step();
    if (step == 0) first = l;
    last = l;
  }
  EXPECT_GT(first.ae.item<double>(), 0.9);
  EXPECT_GT(first.pred.item<double>(), 0.9);
  EXPECT_LT(last.ae.item<double>(), 0.32);
  EXPECT_LT(last.pred.item<double>(), 0.32);
  EXPECT_LT(last.latent.item<double>(), 0.05);
  EXPECT_LT(last.total.item<double>(), 0.32);
}

}  // namespace
}  // namespace carnet::models
