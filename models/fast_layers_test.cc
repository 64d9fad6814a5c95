#include "models/fast_layers.h"

#include <c10/core/InferenceMode.h>
#include <torch/nn.h>
#include <torch/utils.h>

#include <tuple>
#include <vector>

#include "core/torch_runtime.h"
#include "gtest/gtest.h"
#include "models/architecture.h"
#include "models/autoencoder.h"

namespace carnet::models {
namespace {

double MaxAbs(const at::Tensor& t) { return t.abs().max().item<double>(); }
double MaxAbsDiff(const at::Tensor& a, const at::Tensor& b) { return MaxAbs(a - b); }

constexpr FastLayer kLayers[] = {FastLayer::kChannelsLast, FastLayer::kConvTranspose, FastLayer::kBatchNorm};

// Turns all the fast layers on or off for one scope.
class FastLayersScope {
 public:
  explicit FastLayersScope(bool enabled) {
    for (int i = 0; i < 3; ++i) before_[i] = FastLayerEnabled(kLayers[i]);
    SetFastLayers(enabled);
    EXPECT_EQ(FastLayersEnabled(), enabled);
  }
  ~FastLayersScope() {
    for (int i = 0; i < 3; ++i) SetFastLayer(kLayers[i], before_[i]);
  }

 private:
  bool before_[3];
};

struct Grads {
  at::Tensor y, x, w, b;
};

// y = f(x, w, b) and the gradients of sum(y * probe).
template <typename F>
Grads RunWithGrads(F f, const at::Tensor& x0, const at::Tensor& w0, const at::Tensor& b0, const at::Tensor& probe) {
  at::Tensor x = x0.clone().requires_grad_(true), w = w0.clone().requires_grad_(true);
  at::Tensor b = b0.clone().requires_grad_(true);
  at::Tensor y = f(x, w, b);
  (y * probe).sum().backward();
  return {y.detach(), x.grad(), w.grad(), b.grad()};
}

// (in, out, size, stride, padding, output_padding): the decoder's shapes and
// some others.
class ConvTransposeShapes : public ::testing::TestWithParam<std::tuple<int, int, int, int, int, int>> {};

TEST_P(ConvTransposeShapes, MatchesTorchValuesAndGradientsInBothLayouts) {
  const auto [in, out, size, stride, padding, output_padding] = GetParam();
  SetTorchThreads(2);
  SeedTorch(3);
  const at::Tensor x = torch::randn({3, in, size, size});
  const at::Tensor w = torch::randn({in, out, 3, 3});
  const at::Tensor b = torch::randn({out});
  const int64_t out_size = (size - 1) * stride - 2 * padding + 3 + output_padding;
  const at::Tensor probe = torch::randn({3, out, out_size, out_size});
  const std::vector<int64_t> s{stride, stride}, p{padding, padding}, op{output_padding, output_padding};
  const Grads want = RunWithGrads([&](auto& x, auto& w, auto& b) { return torch::conv_transpose2d(x, w, b, s, p, op); },
                         x, w, b, probe);
  for (const bool channels_last : {false, true}) {
    SCOPED_TRACE(channels_last ? "channels-last" : "contiguous");
    const Grads got = RunWithGrads(
        [&](auto& x, auto& w, auto& b) {
          return ConvTranspose2dViaConv(channels_last ? ToChannelsLast(x) : x, w, b, s, p, op);
        },
        x, w, b, probe);
    ASSERT_EQ(got.y.sizes(), want.y.sizes());
    // float32 sums of up to 9 * in (forward) and 3 * 9 * out * size^2
    // (weight gradient) products of unit normals.
    EXPECT_LT(MaxAbsDiff(got.y, want.y), 1e-5 * MaxAbs(want.y));
    EXPECT_LT(MaxAbsDiff(got.x, want.x), 1e-5 * MaxAbs(want.x));
    EXPECT_LT(MaxAbsDiff(got.w, want.w), 1e-5 * MaxAbs(want.w));
    EXPECT_LT(MaxAbsDiff(got.b, want.b), 1e-5 * MaxAbs(want.b));
  }
}

INSTANTIATE_TEST_SUITE_P(Decoder, ConvTransposeShapes,
                         ::testing::Values(std::make_tuple(8, 4, 9, 2, 1, 1), std::make_tuple(2, 1, 16, 2, 1, 1),
                                           std::make_tuple(16, 8, 1, 2, 0, 1), std::make_tuple(4, 6, 7, 1, 1, 0),
                                           std::make_tuple(3, 5, 6, 2, 0, 0)));

TEST(FastConvTranspose2d, SameParametersAndInitialisationAsTorchs) {
  const auto options = torch::nn::ConvTranspose2dOptions(4, 2, 3).stride(2).padding(1).output_padding(1);
  SeedTorch(5);
  torch::nn::ConvTranspose2d plain(options);
  SeedTorch(5);
  FastConvTranspose2d fast(options);
  const auto want = plain->named_parameters(), got = fast->named_parameters();
  ASSERT_EQ(got.keys(), want.keys());
  for (const auto& item : want) EXPECT_TRUE(torch::equal(got[item.key()], item.value())) << item.key();
  const at::Tensor x = torch::randn({2, 4, 5, 5});
  EXPECT_LT(MaxAbsDiff(fast(x), plain(x)), 1e-5);
}

// (channels, batch, side, training, relu)
class BatchNormShapes : public ::testing::TestWithParam<std::tuple<int, int, int, bool, bool>> {};

void CheckBatchNorm(int channels, int batch, int side, bool training, bool relu, bool channels_last) {
  FastLayersScope fast_layers(true);
  SetTorchThreads(2);
  SeedTorch(7);
  const auto options = torch::nn::BatchNorm2dOptions(channels).momentum(0.1).eps(1e-5);
  torch::nn::BatchNorm2d plain(options), fast(options);
  for (auto* bn : {&plain, &fast}) {
    torch::NoGradGuard no_grad;
    (*bn)->weight.uniform_(0.5, 1.5);
    (*bn)->bias.uniform_(-0.5, 0.5);
  }
  fast->weight.data().copy_(plain->weight);
  fast->bias.data().copy_(plain->bias);
  for (auto* bn : {&plain, &fast}) {
    torch::NoGradGuard no_grad;
    (*bn)->running_mean.fill_(0.3);
    (*bn)->running_var.fill_(2.0);
    (*bn)->train(training);
  }
  // Off-centre data, as conv outputs are.
  const at::Tensor x = (torch::randn({batch, channels, side, side}) * 0.7 + 1.5);
  const at::Tensor probe = torch::randn({batch, channels, side, side});
  auto run = [&](torch::nn::BatchNorm2d& bn, bool use_fast) {
    at::Tensor input = (channels_last ? ToChannelsLast(x) : x.clone()).requires_grad_(true);
    at::Tensor y;
    if (use_fast) {
      y = BatchNorm2dReLU(*bn, input, relu);
    } else {
      y = bn(input);
      if (relu) y = torch::relu(y);
    }
    (y * probe).sum().backward();
    return std::make_tuple(y.detach(), input.grad(), bn->weight.grad(), bn->bias.grad());
  };
  const auto [y0, dx0, dw0, db0] = run(plain, false);
  const auto [y1, dx1, dw1, db1] = run(fast, true);
  EXPECT_LT(MaxAbsDiff(y1, y0), 1e-5 * MaxAbs(y0));
  EXPECT_LT(MaxAbsDiff(dx1, dx0), 1e-5 * MaxAbs(dx0));
  EXPECT_LT(MaxAbsDiff(dw1, dw0), 1e-5 * MaxAbs(dw0));
  EXPECT_LT(MaxAbsDiff(db1, db0), 1e-5 * MaxAbs(db0));
  EXPECT_LT(MaxAbsDiff(fast->running_mean, plain->running_mean), 1e-6);
  EXPECT_LT(MaxAbsDiff(fast->running_var, plain->running_var), 1e-6);
  EXPECT_TRUE(torch::equal(fast->num_batches_tracked, plain->num_batches_tracked));
  if (relu) {
    EXPECT_EQ(y1.min().item<float>(), 0.0f);
  }

  // The same bits on one thread as on two.
  const at::Tensor dw1_value = dw1.clone(), db1_value = db1.clone();
  fast->zero_grad();
  SetTorchThreads(1);
  const auto [y2, dx2, dw2, db2] = run(fast, true);
  SetTorchThreads(2);
  EXPECT_TRUE(torch::equal(y2, y1));
  EXPECT_TRUE(torch::equal(dx2, dx1));
  EXPECT_TRUE(torch::equal(dw2, dw1_value));
  EXPECT_TRUE(torch::equal(db2, db1_value));

  // Eval mode without autograd (a frozen backbone under InferenceMode)
  // takes a path without the autograd node: the same bits.
  if (!training) {
    c10::InferenceMode inference;
    const at::Tensor input = channels_last ? ToChannelsLast(x) : x.clone();
    EXPECT_TRUE(torch::equal(BatchNorm2dReLU(*fast, input, relu), y1));
  }
}

TEST_P(BatchNormShapes, MatchesTorchModulesValuesGradientsAndRunningStatistics) {
  for (const bool channels_last : {false, true}) {
    SCOPED_TRACE(channels_last ? "channels-last" : "contiguous");
    CheckBatchNorm(std::get<0>(GetParam()), std::get<1>(GetParam()), std::get<2>(GetParam()),
                   std::get<3>(GetParam()), std::get<4>(GetParam()), channels_last);
  }
}

INSTANTIATE_TEST_SUITE_P(Thin, BatchNormShapes,
                         ::testing::Values(std::make_tuple(1, 4, 64, true, true), std::make_tuple(2, 3, 40, true, true),
                                           std::make_tuple(3, 2, 9, true, false),
                                           std::make_tuple(8, 5, 16, false, true),
                                           std::make_tuple(48, 6, 1, true, true),
                                           std::make_tuple(16, 2, 7, false, false)));

struct AeStep {
  at::Tensor latent, image, first_weight_grad, last_weight_grad;
};

// One training-mode forward and backward of ae_64_64 from seeded weights.
AeStep RunAe(bool fast) {
  FastLayersScope scope(fast);
  SetTorchThreads(2);
  SeedTorch(11);
  Autoencoder ae(*BuiltinArchitecture("ae_64_64"));
  ae->train();
  const at::Tensor images = torch::rand({6, 1, 64, 64});
  const at::Tensor latent = ae->Encode(images);
  const at::Tensor image = ae->Decode(latent);
  (image - images).square().mean().backward();
  at::Tensor last_conv_weight;  // the decoder's last transposed convolution
  for (const at::Tensor& p : ae->parameters()) {
    if (p.dim() == 4) last_conv_weight = p;
  }
  return {latent.detach(), image.detach(), ae->parameters().front().grad(), last_conv_weight.grad()};
}

TEST(FastLayers, AutoencoderStepMatchesTorchLayersAndIsBitwiseRepeatable) {
  const AeStep slow = RunAe(false), fast = RunAe(true), again = RunAe(true);
  EXPECT_TRUE(fast.image.is_contiguous());
  ASSERT_GT(MaxAbs(slow.image), 0.1);
  EXPECT_LT(MaxAbsDiff(fast.latent, slow.latent), 1e-5 * MaxAbs(slow.latent));
  EXPECT_LT(MaxAbsDiff(fast.image, slow.image), 1e-5 * MaxAbs(slow.image));
  // Near the loss the gradients are well conditioned. Through 13 train-mode
  // batch norms of 6 maps they are differences of nearly equal sums, so the
  // first layer's is compared to the run-to-run bits only (the layers'
  // gradients are compared one by one above).
  EXPECT_LT(MaxAbsDiff(fast.last_weight_grad, slow.last_weight_grad), 1e-4 * MaxAbs(slow.last_weight_grad));
  EXPECT_TRUE(torch::equal(fast.image, again.image));
  EXPECT_TRUE(torch::equal(fast.first_weight_grad, again.first_weight_grad));
  EXPECT_TRUE(torch::equal(fast.last_weight_grad, again.last_weight_grad));
}

}  // namespace
}  // namespace carnet::models
