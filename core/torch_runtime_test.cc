#include "core/torch_runtime.h"

#include <malloc.h>
#include <torch/types.h>
#include <torch/version.h>

#include <cstdlib>
#include <string>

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

// The version run records carry is the one the headers were built with, and
// at least 1.13: the fast layers and the golden tolerances were checked there.
TEST(TorchRuntime, ReportsTheBuiltVersionAtLeast113) {
  EXPECT_EQ(TorchVersion(), std::to_string(TORCH_VERSION_MAJOR) + "." + std::to_string(TORCH_VERSION_MINOR) + "." +
                                std::to_string(TORCH_VERSION_PATCH));
  EXPECT_GE(TORCH_VERSION_MAJOR * 100 + TORCH_VERSION_MINOR, 113) << TorchVersion();
}

// Debian builds link OpenBLAS ahead of LibTorch (third_party/system_libs.bzl),
// so GEMMs never fall to the reference BLAS that libblas.so.3 may point at.
TEST(TorchRuntime, GemmsRunOnTheLinkedBlas) {
  const std::string blas = BlasLibrary();
#ifdef CARNET_LINKS_OPENBLAS
  EXPECT_NE(blas.find("openblas-openmp"), std::string::npos) << blas;
#endif
  EXPECT_FALSE(blas.empty());
  // And a GEMM through it is right.
  const torch::Tensor a = torch::arange(6, torch::kFloat).reshape({2, 3});
  const torch::Tensor b = torch::arange(12, torch::kFloat).reshape({3, 4});
  EXPECT_TRUE(torch::equal(torch::mm(a, b), torch::mm(a.to(torch::kDouble), b.to(torch::kDouble)).to(torch::kFloat)));
}

}  // namespace
}  // namespace carnet
