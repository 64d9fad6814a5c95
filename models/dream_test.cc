#include "models/dream.h"

#include <torch/types.h>
#include <torch/utils.h>

#include <vector>

#include "gtest/gtest.h"
#include "models/architecture.h"

namespace carnet::models {
namespace {

TEST(DreamCarnet, RollsTheRecurrentNetOnItsOwnPredictions) {
  torch::manual_seed(3);
  Carnet carnet(*LoadArchitecture("ae_64_64"));
  const at::Tensor window = torch::rand({4, 1, 64, 64});
  DreamOptions options;
  options.steps = 2;
  auto dream = DreamCarnet(*carnet, window, options);
  ASSERT_TRUE(dream.ok()) << dream.status();
  torch::NoGradGuard no_grad;
  // Step 1 is l(4|3), CARNet's prediction after the window.
  const at::Tensor latents = carnet->autoencoder()->Encode(window).unsqueeze(0);
  const at::Tensor first = carnet->Recur(latents).select(1, 3);
  EXPECT_TRUE(torch::allclose(dream->latents[0], first[0], 1e-5, 1e-5));
  // For a GRU the hidden state is the prediction, so step 2 is one GRU step
  // from h = first with input first.
  const at::Tensor second = carnet->Recur(first.unsqueeze(1)).select(1, 0);
  EXPECT_TRUE(torch::allclose(dream->latents[1], second[0], 1e-5, 1e-5));
  EXPECT_EQ(dream->frames.sizes(), (std::vector<int64_t>{2, 1, 64, 64}));
}

TEST(DreamCarnet, RefusesSensorFusionAndChecksTheAction) {
  CarnetOptions fused;
  fused.num_sensors = 4;
  Carnet carnet(*LoadArchitecture("ae_64_64"), fused);
  EXPECT_FALSE(DreamCarnet(*carnet, torch::rand({3, 1, 64, 64}), DreamOptions()).ok());
  Carnet plain(*LoadArchitecture("ae_64_64"));
  DreamOptions options;
  options.action = 2;  // an unconditioned CARNet takes none
  EXPECT_FALSE(DreamCarnet(*plain, torch::rand({3, 1, 64, 64}), options).ok());
}

}  // namespace
}  // namespace carnet::models
