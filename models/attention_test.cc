#include "models/attention.h"

#include <torch/torch.h>

#include "gtest/gtest.h"
#include "models/autoencoder.h"
#include "models/golden_testing.h"
#include "models/state_dict.h"

namespace carnet::models {
namespace {

TEST(LocalSelfAttention2d, ParametersAndNames) {
  LocalSelfAttention2d att(1, 2, 3, 1);
  EXPECT_EQ(CountParameters(*att), 12);  // q,k,v 2 each + rel_h 3 + rel_w 3
  const TensorDict state = ModuleStateDict(*att);
  for (const char* key : {"query_conv.weight", "key_conv.weight", "value_conv.weight", "rel_h", "rel_w"}) {
    EXPECT_TRUE(state.count(key)) << key;
  }
  EXPECT_EQ(state.at("rel_h").sizes(), (std::vector<int64_t>{1, 1, 1, 3, 1}));
  EXPECT_EQ(state.at("rel_w").sizes(), (std::vector<int64_t>{1, 1, 1, 1, 3}));
}

TEST(LocalSelfAttention2d, ConstantValuesPassThrough) {
  // With v constant over the window (interior of a constant image), the
  // softmax-weighted sum is that constant whatever the keys are.
  LocalSelfAttention2d att(1, 2, 3, 1);
  torch::NoGradGuard no_grad;
  const at::Tensor x = torch::full({1, 1, 6, 6}, 0.5);
  const at::Tensor out = att(x);
  ASSERT_EQ(out.sizes(), (std::vector<int64_t>{1, 2, 6, 6}));
  const at::Tensor v = att->named_parameters()["value_conv.weight"].flatten() * 0.5;
  const at::Tensor interior = out.index({0, torch::indexing::Slice(), torch::indexing::Slice(1, 5),
                                         torch::indexing::Slice(1, 5)});
  for (int c = 0; c < 2; ++c) {
    EXPECT_LT((interior[c] - v[c]).abs().max().item<double>(), 1e-6);
  }
}

TEST(AttentionAutoencoder, MatchesReference) {
  TensorDict golden = LoadGolden("attention_ae_256_128");
  auto arch = BuiltinArchitecture("attention_ae_256_128");
  ASSERT_TRUE(arch.ok());
  Autoencoder ae(*arch);
  EXPECT_EQ(CountParameters(*ae), 296809);
  EXPECT_EQ(golden.at("num_params").item<int64_t>(), 296809);
  const absl::Status loaded = LoadStateDict(*ae, SubDict(golden, "param."), ReferenceNameRules(), "attention");
  ASSERT_TRUE(loaded.ok()) << loaded;
  torch::NoGradGuard no_grad;
  ae->eval();
  const at::Tensor z = ae->Encode(golden.at("input"));
  EXPECT_LT(MaxAbsDiff(z, golden.at("latent")), kLatentTolerance);
  EXPECT_LT(MaxAbsDiff(ae->Decode(z), golden.at("recon")), kImageTolerance);
}

}  // namespace
}  // namespace carnet::models
