#include "models/freeze.h"

#include <torch/nn.h>
#include <torch/utils.h>

#include "gtest/gtest.h"

namespace carnet::models {
namespace {

struct NetImpl : torch::nn::Module {
  NetImpl() {
    body = register_module("body", torch::nn::Sequential(torch::nn::Linear(3, 4), torch::nn::BatchNorm1d(4)));
    head = register_module("head", torch::nn::Linear(4, 2));
  }
  torch::nn::Sequential body{nullptr};
  torch::nn::Linear head{nullptr};
};
TORCH_MODULE(Net);

TEST(Freeze, StopsGradientsAndBatchNormStatistics) {
  torch::manual_seed(0);
  Net net;
  ASSERT_TRUE(FreezePrefixes(*net, {"body."}).ok());
  EXPECT_TRUE(IsFrozen(*net->body));
  EXPECT_FALSE(IsFrozen(*net));
  EXPECT_TRUE(net->head->is_training());
  // Only the head is left for the optimiser: Linear(4, 2) = 10 elements.
  int64_t trainable = 0;
  for (const auto& p : TrainableParameters(*net)) trainable += p.numel();
  EXPECT_EQ(trainable, 10);

  const at::Tensor running_mean = net->body[1]->as<torch::nn::BatchNorm1d>()->running_mean.clone();
  const at::Tensor loss = net->head(net->body->forward(torch::randn({8, 3}))).square().sum();
  loss.backward();
  EXPECT_TRUE(torch::equal(net->body[1]->as<torch::nn::BatchNorm1d>()->running_mean, running_mean));
  for (const auto& p : net->body->parameters()) EXPECT_FALSE(p.grad().defined());
  EXPECT_TRUE(net->head->weight.grad().defined());
}

TEST(Freeze, CheckFrozenNamesWhatIsNotFrozen) {
  Net net;
  Freeze(*net);
  EXPECT_TRUE(CheckFrozen(*net, "net").ok());
  net->head->train();
  absl::Status s = CheckFrozen(*net, "net");
  EXPECT_EQ(s.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(s.message().find("'head'"), std::string::npos) << s;
  net->head->eval();
  net->head->bias.requires_grad_(true);
  s = CheckFrozen(*net, "net");
  EXPECT_NE(s.message().find("'head.bias' requires grad"), std::string::npos) << s;
}

TEST(Freeze, UnknownPrefixChangesNothing) {
  Net net;
  const absl::Status s = FreezePrefixes(*net, {"body.", "tail."});
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("'tail.'"), std::string::npos) << s;
  EXPECT_NE(s.message().find("body, head"), std::string::npos) << s;
  EXPECT_TRUE(net->body->is_training());
  EXPECT_EQ(TrainableParameters(*net).size(), net->parameters().size());
}

TEST(Freeze, PrefixesOfATrainingLoop) {
  EXPECT_TRUE(UnderPrefix("body.0.weight", {"body."}));
  EXPECT_TRUE(UnderPrefix("body", {"body."}));
  EXPECT_FALSE(UnderPrefix("bodyguard.weight", {"body."}));
  Net net;
  const std::vector<at::Tensor> trainable = FreezeParametersUnder(*net, {"body."});
  EXPECT_EQ(trainable.size(), 2u);  // head weight and bias
  for (const auto& p : net->body->parameters()) EXPECT_FALSE(p.requires_grad());
  TrainExceptUnder(*net, {"body."});
  EXPECT_TRUE(net->is_training());
  EXPECT_TRUE(net->head->is_training());
  EXPECT_TRUE(IsFrozen(*net->body));
}

}  // namespace
}  // namespace carnet::models
