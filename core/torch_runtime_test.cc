#include "core/torch_runtime.h"

#include <torch/torch.h>

#include "gtest/gtest.h"

namespace carnet {
namespace {

TEST(TorchRuntime, SameSeedGivesBitwiseSameDraws) {
  SetTorchThreads(2);
  EXPECT_EQ(TorchThreads(), 2);
  SeedTorch(99);
  torch::Tensor a = torch::randn({64, 64});
  SeedTorch(99);
  torch::Tensor b = torch::randn({64, 64});
  EXPECT_TRUE(torch::equal(a, b));
  SeedTorch(100);
  EXPECT_FALSE(torch::equal(a, torch::randn({64, 64})));
}

TEST(TorchRuntime, ReportsVersion) { EXPECT_EQ(TorchVersion().rfind("1.", 0) == 0 || TorchVersion().rfind("2.", 0) == 0, true); }

}  // namespace
}  // namespace carnet
