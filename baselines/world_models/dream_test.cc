#include "baselines/world_models/dream.h"

#include <ATen/CPUGeneratorImpl.h>
#include <torch/types.h>
#include <torch/utils.h>

#include "baselines/world_models/testing.h"
#include "gtest/gtest.h"

namespace carnet::world_models {
namespace {

WorldModelOptions TinyOptions(int conditioning = 0) {
  WorldModelOptions options;
  options.conditioning = conditioning;
  options.rnn_hidden = 32;
  options.controller = {.hidden = {8}, .num_actions = 3};
  return options;
}

TEST(DreamWorldModel, FeedsItsOwnDrawsBackThroughTheCarriedState) {
  torch::manual_seed(1);
  WorldModel model(TinyArchitecture(), TinyOptions());
  const at::Tensor window = TinyWindows(1, 4)[0];
  at::Generator gen = at::detail::createCPUGenerator(3);
  DreamOptions options;
  options.steps = 3;
  options.temperature = 0.0;
  auto dream = DreamWorldModel(*model, window, options, gen);
  ASSERT_TRUE(dream.ok()) << dream.status();
  ASSERT_EQ(dream->frames.sizes(), (std::vector<int64_t>{3, 1, 32, 32}));

  // The same rollout by hand: one LSTM pass over the window means plus the
  // dreamed latents, each step's most likely component mean being the next input.
  torch::NoGradGuard no_grad;
  const at::Tensor z = model->vae()->Encode(window).mu;  // (T, L)
  const at::Tensor sequence = torch::cat({z, dream->latents.slice(0, 0, 2)}, 0).unsqueeze(0);
  const MdnRnnOutput out = model->mdn_rnn()->Forward(sequence);
  const at::Tensor best = out.mixture.log_pi.argmax(-1);  // (1, T + 2)
  for (int i = 0; i < 3; ++i) {
    const int64_t step = 3 + i, k = best[0][step].item<int64_t>();
    EXPECT_TRUE(torch::allclose(dream->latents[i], out.mixture.mu[0][step][k], 1e-5, 1e-5)) << "step " << i;
  }
  EXPECT_TRUE(torch::equal(dream->frames, model->vae()->Decode(dream->latents)));
}

TEST(DreamWorldModel, IsSeededAndChecksItsOptions) {
  torch::manual_seed(2);
  WorldModel model(TinyArchitecture(), TinyOptions(/*conditioning=*/4));
  const at::Tensor window = TinyWindows(1, 3)[0];
  DreamOptions options;
  options.steps = 4;
  options.action = 2;
  at::Generator a = at::detail::createCPUGenerator(5), b = at::detail::createCPUGenerator(5);
  auto one = DreamWorldModel(*model, window, options, a);
  auto two = DreamWorldModel(*model, window, options, b);
  ASSERT_TRUE(one.ok() && two.ok()) << one.status();
  EXPECT_TRUE(torch::equal(one->frames, two->frames));
  options.action = 7;
  const absl::Status bad = DreamWorldModel(*model, window, options, a).status();
  EXPECT_EQ(bad.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(bad.message().find("[0, 4)"), std::string::npos) << bad;
}

}  // namespace
}  // namespace carnet::world_models
