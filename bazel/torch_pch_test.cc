// Compiled with the LibTorch PCH (carnet_cc_test gives it to targets that
// depend on @libtorch): this file includes no LibTorch header, so it builds
// only while the PCH reaches the compile, i.e. while torch translation units
// get the speed-up that bazel/torch_pch.bzl is there for.
#include <gtest/gtest.h>

#ifndef __clang__
#error "the LibTorch PCH needs clang (.bazelrc: --repo_env=CC=clang)"
#endif

namespace {

TEST(TorchPchTest, LibTorchIsThereWithoutAnInclude) {
  const at::Tensor t = torch::arange(4, torch::kFloat);
  EXPECT_EQ(t.sum().item<float>(), 6.0f);
  torch::nn::Linear linear(3, 2);  // the C++ API's modules too, not only ATen
  EXPECT_EQ(linear->weight.sizes(), (std::vector<int64_t>{2, 3}));
}

}  // namespace
