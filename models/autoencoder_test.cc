#include "models/autoencoder.h"

#include <torch/types.h>
#include <torch/utils.h>

#include "core/torch_runtime.h"
#include "gtest/gtest.h"
#include "models/testing.h"
#include "models/state_dict.h"

namespace carnet::models {
namespace {

Autoencoder MakeAe(const std::string& name) {
  auto arch = BuiltinArchitecture(name);
  EXPECT_TRUE(arch.ok()) << arch.status();
  return Autoencoder(*arch);
}

// Parameters implied by the layer list, counted independently of torch.
int64_t ExpectedParameters(const Architecture& arch) {
  int64_t n = 0;
  for (const auto* section : {&arch.pre, &arch.encoder, &arch.decoder}) {
    for (const LayerSpec& l : *section) {
      if (l.kind == LayerKind::kConv || l.kind == LayerKind::kConvTranspose) {
        n += int64_t{l.in} * l.out * l.kernel * l.kernel + l.out;
      } else if (l.kind == LayerKind::kBatchNorm) {
        n += 2 * l.out;
      } else if (l.kind == LayerKind::kAttention) {
        n += 3 * int64_t{l.in} * l.out + l.out * l.kernel;  // q,k,v 1x1 + rel_h, rel_w
      }
    }
  }
  return n;
}

class GoldenAe : public ::testing::TestWithParam<std::pair<std::string, int64_t>> {};

TEST_P(GoldenAe, MatchesReferenceInEvalAndTrainMode) {
  const auto& [latent, spec_params] = GetParam();
  const std::string name = "ae_256_" + latent;
  TensorDict golden = LoadGolden(name);
  Autoencoder ae = MakeAe(name);
  EXPECT_EQ(CountParameters(*ae), spec_params);
  EXPECT_EQ(golden.at("num_params").item<int64_t>(), spec_params);
  ASSERT_TRUE(LoadStateDict(*ae, SubDict(golden, "param."), ReferenceNameRules(), name).ok());
  torch::NoGradGuard no_grad;
  const at::Tensor input = golden.at("input");

  ae->eval();
  const at::Tensor z = ae->Encode(input);
  EXPECT_LT(MaxAbsDiff(z, golden.at("latent")), kLatentTolerance);
  EXPECT_LT(MaxAbsDiff(ae->Decode(z), golden.at("recon")), kImageTolerance);
  EXPECT_GE(z.min().item<float>(), 0.0f);  // after ReLU

  ae->train();  // batch statistics
  const at::Tensor z_train = ae->Encode(input);
  EXPECT_LT(MaxAbsDiff(z_train, golden.at("latent_train")), kTrainLatentTolerance);
  EXPECT_LT(MaxAbsDiff(ae->Decode(z_train), golden.at("recon_train")), kTrainImageTolerance);
  EXPECT_GT(MaxAbsDiff(z_train, z), 1e-3);  // the two modes really differ
}

INSTANTIATE_TEST_SUITE_P(Spec, GoldenAe,
                         ::testing::Values(std::make_pair(std::string("64"), int64_t{120915}),
                                           std::make_pair(std::string("128"), int64_t{296775}),
                                           std::make_pair(std::string("256"), int64_t{1183227})));

TEST(Autoencoder, ParameterCountsFollowTheLayerLists) {
  for (const std::string& name : BuiltinArchitectureNames()) {
    auto arch = BuiltinArchitecture(name);
    ASSERT_TRUE(arch.ok());
    EXPECT_EQ(CountParameters(*Autoencoder(*arch)), ExpectedParameters(*arch)) << name;
  }
}

TEST(Autoencoder, ShapesOfSmallProfile) {
  Autoencoder ae = MakeAe("ae_64_64");
  torch::NoGradGuard no_grad;
  ae->eval();
  const at::Tensor z = ae->Encode(torch::rand({3, 1, 64, 64}));
  EXPECT_EQ(z.sizes(), (std::vector<int64_t>{3, 64}));
  EXPECT_EQ(ae->Decode(z).sizes(), (std::vector<int64_t>{3, 1, 64, 64}));
}

TEST(Autoencoder, Latent256At64x64) {
  Autoencoder ae = MakeAe("ae_64_256");
  torch::NoGradGuard no_grad;
  ae->eval();
  const at::Tensor z = ae->Encode(torch::rand({2, 1, 64, 64}));
  EXPECT_EQ(z.sizes(), (std::vector<int64_t>{2, 256}));
  EXPECT_EQ(ae->Decode(z).sizes(), (std::vector<int64_t>{2, 1, 64, 64}));
}

TEST(Autoencoder, SameSeedIsBitwiseEqual) {
  auto run = [] {
    SeedTorch(7);
    Autoencoder ae = MakeAe("ae_64_128");
    const at::Tensor x = torch::rand({4, 1, 64, 64});
    at::Tensor y = ae->forward(x);  // train mode
    y.sum().backward();
    return std::make_pair(y.detach(), ae->named_parameters()["encoder.0.weight"].grad().clone());
  };
  const auto a = run();
  const auto b = run();
  EXPECT_TRUE(torch::equal(a.first, b.first));
  EXPECT_TRUE(torch::equal(a.second, b.second));
}

}  // namespace
}  // namespace carnet::models
