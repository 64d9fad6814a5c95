#include "rl/q_head.h"

#include <ATen/CPUGeneratorImpl.h>
#include <torch/nn.h>
#include <torch/optim/adam.h>
#include <torch/torch.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "gtest/gtest.h"

namespace carnet::rl {
namespace {

// The DQN head's shape (rl/dqn_agent.h): 256 features, 128-128-64, 9 actions.
constexpr int64_t kIn = 256, kOut = 9;
const std::vector<int64_t> kHidden = {128, 128, 64};

// Both sides are float32 over the same GEMMs on this machine; they differ
// only in summation order (grad W as (dY^T X) against autograd's (X^T dY)^T,
// one norm against a norm of norms, fused multiply-adds inside ATen's Adam
// kernels), i.e. a few float32 ulps of each value's scale.
constexpr double kRelTolerance = 1e-5;

// max |a - b| / max |b|, printed so that the margin under kRelTolerance is
// visible in the test log on every machine (ci/isa_caps runs this test too).
double MaxAbsDiffOverScale(const at::Tensor& a, const at::Tensor& b) {
  const double scale = std::max(b.abs().max().item<double>(), 1e-30);
  const double d = (a - b).abs().max().item<double>() / scale;
  std::printf("  relative difference %.3g\n", d);
  return d;
}

// torch.nn.Sequential of Linear + ReLU built and initialised as the DQN agent
// built its head before rl/q_head existed.
torch::nn::Sequential TorchHead(uint64_t seed) {
  torch::nn::Sequential head;
  at::Generator gen = at::detail::createCPUGenerator(seed);
  int64_t width = kIn;
  std::vector<int64_t> widths = kHidden;
  widths.push_back(kOut);
  for (size_t i = 0; i < widths.size(); ++i) {
    torch::nn::Linear linear(width, widths[i]);
    torch::NoGradGuard no_grad;
    const double bound = 1.0 / std::sqrt(static_cast<double>(width));
    linear->weight.uniform_(-bound, bound, gen);
    linear->bias.uniform_(-bound, bound, gen);
    head->push_back(linear);
    if (i + 1 < widths.size()) head->push_back(torch::nn::ReLU());
    width = widths[i];
  }
  return head;
}

MlpQHead Head(uint64_t seed) {
  MlpQHead head(kIn, kHidden, kOut);
  head.InitLikeTorchLinear(seed);
  return head;
}

TEST(MlpQHead, InitialisesAndComputesQExactlyAsTorchLinear) {
  const MlpQHead head = Head(7);
  torch::nn::Sequential reference = TorchHead(7);
  const std::vector<at::Tensor>& ours = head.Parameters();
  const std::vector<at::Tensor> theirs = reference->parameters();
  ASSERT_EQ(ours.size(), theirs.size());
  for (size_t i = 0; i < ours.size(); ++i) EXPECT_TRUE(torch::equal(ours[i], theirs[i])) << "tensor " << i;
  EXPECT_EQ(head.num_parameters(), 58249);

  const at::Tensor x = torch::randn({64, kIn}, at::detail::createCPUGenerator(1));
  torch::NoGradGuard no_grad;
  EXPECT_TRUE(torch::equal(head.Forward(x), reference->forward(x)));
  EXPECT_TRUE(torch::equal(head.Forward(x[3].unsqueeze(0)), reference->forward(x[3].unsqueeze(0))));
}

TEST(MlpQHead, BackwardMatchesAutograd) {
  MlpQHead head = Head(3);
  torch::nn::Sequential reference = TorchHead(3);
  at::Generator gen = at::detail::createCPUGenerator(2);
  const at::Tensor x = torch::randn({64, kIn}, gen);
  const at::Tensor grad_q = torch::randn({64, kOut}, gen);

  std::vector<at::Tensor> inputs;
  head.Forward(x, &inputs);
  head.Backward(inputs, grad_q);

  (reference->forward(x) * grad_q).sum().backward();
  const std::vector<at::Tensor>& ours = head.Gradients();
  const std::vector<at::Tensor> theirs = reference->parameters();
  for (size_t i = 0; i < ours.size(); ++i) {
    EXPECT_LT(MaxAbsDiffOverScale(ours[i], theirs[i].grad()), kRelTolerance) << "gradient " << i;
  }
}

TEST(ClipGradNorm, MatchesTorchClipGradNorm) {
  torch::nn::Sequential reference = TorchHead(4);
  MlpQHead head = Head(4);
  at::Generator gen = at::detail::createCPUGenerator(5);
  const at::Tensor x = torch::randn({64, kIn}, gen);
  (reference->forward(x) * 10).sum().backward();
  at::Tensor flat = torch::cat([&] {
    std::vector<at::Tensor> g;
    for (const at::Tensor& p : reference->parameters()) g.push_back(p.grad().flatten());
    return g;
  }());
  ASSERT_EQ(flat.numel(), head.num_parameters());

  for (const double max_norm : {1.0, 1e6}) {  // clipping, and not
    head.grad().copy_(flat);
    const double norm = ClipGradNorm(head.grad(), max_norm);
    torch::nn::Sequential copy = TorchHead(4);
    std::vector<at::Tensor> params = copy->parameters();
    for (size_t i = 0; i < params.size(); ++i) params[i].mutable_grad() = reference->parameters()[i].grad().clone();
    const double theirs = torch::nn::utils::clip_grad_norm_(params, max_norm);
    EXPECT_NEAR(norm, theirs, kRelTolerance * theirs);
    const std::vector<at::Tensor>& views = head.Gradients();
    for (size_t i = 0; i < params.size(); ++i) {
      EXPECT_LT(MaxAbsDiffOverScale(views[i], params[i].grad()), kRelTolerance) << "max_norm " << max_norm;
    }
  }
}

TEST(FlatAdam, FollowsTorchAdamOverManySteps) {
  torch::nn::Sequential reference = TorchHead(6);
  MlpQHead head = Head(6);
  torch::optim::Adam adam(reference->parameters(), torch::optim::AdamOptions(5e-3));
  FlatAdam flat_adam(head.num_parameters(), 5e-3);
  at::Generator gen = at::detail::createCPUGenerator(8);
  for (int step = 0; step < 20; ++step) {
    const at::Tensor x = torch::randn({64, kIn}, gen);
    const at::Tensor grad_q = torch::randn({64, kOut}, gen);
    // Each side with its own gradient at its own weights: the comparison is of
    // the whole update loop, as the agent runs it.
    std::vector<at::Tensor> inputs;
    head.Forward(x, &inputs);
    head.Backward(inputs, grad_q);
    flat_adam.Step(head.flat(), head.grad());
    adam.zero_grad();
    (reference->forward(x) * grad_q).sum().backward();
    adam.step();
  }
  EXPECT_EQ(flat_adam.step(), 20);
  const std::vector<at::Tensor>& ours = head.Parameters();
  const std::vector<at::Tensor> theirs = reference->parameters();
  for (size_t i = 0; i < ours.size(); ++i) {
    EXPECT_LT(MaxAbsDiffOverScale(ours[i], theirs[i]), kRelTolerance) << "tensor " << i;
  }
}

TEST(MlpQHead, UpdatesAreBitwiseReproducible) {
  const auto run = [] {
    MlpQHead head = Head(9);
    FlatAdam adam(head.num_parameters(), 1e-3);
    at::Generator gen = at::detail::createCPUGenerator(10);
    for (int step = 0; step < 5; ++step) {
      std::vector<at::Tensor> inputs;
      head.Forward(torch::randn({64, kIn}, gen), &inputs);
      head.Backward(inputs, torch::randn({64, kOut}, gen));
      ClipGradNorm(head.grad(), 1.0);
      adam.Step(head.flat(), head.grad());
    }
    return head.flat().clone();
  };
  EXPECT_TRUE(torch::equal(run(), run()));
}

}  // namespace
}  // namespace carnet::rl
