#include "models/attention.h"

#include <torch/types.h>
#include <torch/utils.h>
#include <torch/autograd.h>

#include <tuple>
#include <vector>

#include "gtest/gtest.h"
#include "models/autoencoder.h"
#include "models/testing.h"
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

// The reference code's formulation, written plainly (unfold the padded keys
// and values into k x k windows, add rel_h / rel_w, softmax, weighted sum).
at::Tensor PlainAttention(LocalSelfAttention2d& att, const at::Tensor& x, int64_t k, int64_t padding) {
  auto params = att->named_parameters();
  const int64_t n = x.size(0), c = params["query_conv.weight"].size(0), h = x.size(2), w = x.size(3);
  const at::Tensor padded = torch::constant_pad_nd(x, {padding, padding, padding, padding});
  const at::Tensor q = torch::conv2d(x, params["query_conv.weight"]);
  at::Tensor keys = torch::conv2d(padded, params["key_conv.weight"]).unfold(2, k, 1).unfold(3, k, 1);
  at::Tensor values = torch::conv2d(padded, params["value_conv.weight"]).unfold(2, k, 1).unfold(3, k, 1);
  std::vector<at::Tensor> halves = keys.split(c / 2, 1);
  keys = torch::cat({halves[0] + params["rel_h"], halves[1] + params["rel_w"]}, 1).reshape({n, c, h, w, k * k});
  values = values.reshape({n, c, h, w, k * k});
  return (torch::softmax(q.unsqueeze(-1) * keys, -1) * values).sum(-1);
}

TEST(LocalSelfAttention2d, ValuesAndGradientsMatchThePlainFormulation) {
  torch::manual_seed(3);
  for (const auto& [in, out, size] : {std::tuple<int64_t, int64_t, int64_t>{1, 2, 9}, {3, 4, 7}, {2, 6, 16}}) {
    LocalSelfAttention2d att(in, out, 3, 1);
    const at::Tensor x = torch::randn({2, in, size, size}).requires_grad_(true);
    const at::Tensor g = torch::randn({2, out, size, size});
    const at::Tensor fast = att(x);
    auto [dx_fast, dq_fast, drel_fast] = [&] {
      const auto grads = torch::autograd::grad({fast}, {x, att->named_parameters()["query_conv.weight"],
                                                        att->named_parameters()["rel_h"]}, {g});
      return std::make_tuple(grads[0], grads[1], grads[2]);
    }();
    const at::Tensor plain = PlainAttention(att, x, 3, 1);
    const auto want = torch::autograd::grad({plain}, {x, att->named_parameters()["query_conv.weight"],
                                                      att->named_parameters()["rel_h"]}, {g});
    EXPECT_LT(MaxAbsDiff(fast, plain), 1e-5) << in << ">" << out << " at " << size;
    EXPECT_LT(MaxAbsDiff(dx_fast, want[0]), 1e-5 * (1 + want[0].abs().max().item<double>()));
    EXPECT_LT(MaxAbsDiff(dq_fast, want[1]), 1e-5 * (1 + want[1].abs().max().item<double>()));
    EXPECT_LT(MaxAbsDiff(drel_fast, want[2]), 1e-5 * (1 + want[2].abs().max().item<double>()));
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
