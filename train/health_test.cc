#include "train/health.h"

#include <torch/types.h>

#include "gtest/gtest.h"

namespace carnet::train {
namespace {

TEST(ReconstructionSpread, IsZeroForAConstantDecoderAndOneForTheInputs) {
  torch::manual_seed(2);
  const at::Tensor inputs = torch::rand({8, 1, 16, 16});
  EXPECT_DOUBLE_EQ(ReconstructionSpread(inputs, inputs), 1.0);
  const at::Tensor constant = inputs.mean(0, /*keepdim=*/true).expand_as(inputs).contiguous();
  EXPECT_NEAR(ReconstructionSpread(constant, inputs), 0.0, 1e-12);
  // Half the deviation from the mean image: half the spread.
  const at::Tensor half = constant + 0.5 * (inputs - constant);
  EXPECT_NEAR(ReconstructionSpread(half, inputs), 0.5, 1e-6);
  // By hand: two 1x1x1 images 0 and 1 (std 0.5) against 0.25 and 0.5 (std 0.125).
  EXPECT_NEAR(ReconstructionSpread(torch::tensor({0.25, 0.5}).view({2, 1, 1, 1}),
                                   torch::tensor({0.0, 1.0}).view({2, 1, 1, 1})),
              0.25, 1e-12);
}

TEST(ClassifierHealth, FlagsAHeadNoBetterThanTheMajorityClass) {
  const auto constant = ClassifierHealth(Json{{"val_accuracy", 42.03}, {"val_majority_rate", 42.03}});
  ASSERT_EQ(constant.size(), 1u);
  EXPECT_EQ(constant[0].name, "accuracy_over_majority");
  EXPECT_DOUBLE_EQ(constant[0].value, 0.0);
  EXPECT_FALSE(constant[0].ok());
  const auto learnt = ClassifierHealth(Json{{"val_accuracy", 72.5}, {"val_majority_rate", 42.0}});
  EXPECT_DOUBLE_EQ(learnt[0].value, 30.5);
  EXPECT_TRUE(learnt[0].ok());
  EXPECT_TRUE(ClassifierHealth(Json{{"val_accuracy", 50.0}}).empty());
}

}  // namespace
}  // namespace carnet::train
