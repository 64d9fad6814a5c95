#include "core/torch_runtime.h"

#include <malloc.h>
#include <torch/torch.h>

#include <cstdlib>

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

TEST(TorchRuntime, KeepFreedTensorMemoryServesBigBlocksFromTheHeap) {
  KeepFreedTensorMemory();
  const size_t mapped_before = mallinfo2().hblkhd;
  void* block = std::malloc(8 << 20);  // above glibc's default mmap threshold
  ASSERT_NE(block, nullptr);
  static_cast<volatile char*>(block)[0] = 1;  // a real use: the pair is not optimised away
  EXPECT_EQ(mallinfo2().hblkhd, mapped_before);
  std::free(block);
}

TEST(TorchRuntime, ReportsVersion) { EXPECT_EQ(TorchVersion().rfind("1.", 0) == 0 || TorchVersion().rfind("2.", 0) == 0, true); }

}  // namespace
}  // namespace carnet
