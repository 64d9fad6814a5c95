// Compiled with //bazel:torch_pch (carnet_cc_test gives it to targets that
// depend on @libtorch): this file includes no LibTorch, abseil or json
// header, so it builds only while the PCH reaches the compile, i.e. while
// torch translation units get the speed-up that bazel/precompiled_header.bzl
// is there for.
#include <gtest/gtest.h>

#ifndef __clang__
#error "the precompiled headers need clang (.bazelrc: --repo_env=CC=clang)"
#endif

namespace {

TEST(TorchPchTest, LibTorchIsThereWithoutAnInclude) {
  const at::Tensor t = torch::arange(4, torch::kFloat);
  EXPECT_EQ(t.sum().item<float>(), 6.0f);
  torch::nn::Linear linear(3, 2);  // the C++ API's modules too, not only ATen
  EXPECT_EQ(linear->weight.sizes(), (std::vector<int64_t>{2, 3}));
}

TEST(TorchPchTest, TheCommonHeadersAreThereToo) {
  const absl::StatusOr<nlohmann::json> shape = nlohmann::json(torch::zeros({2, 5}).sizes().vec());
  ASSERT_TRUE(shape.ok());
  EXPECT_EQ(absl::StrCat(shape->dump()), "[2,5]");
}

}  // namespace
