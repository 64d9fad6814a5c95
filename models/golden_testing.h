// Test helpers for the golden fixtures (external/shared/golden, data dep
// @shared//:golden).
#ifndef CARNET_MODELS_GOLDEN_TESTING_H_
#define CARNET_MODELS_GOLDEN_TESTING_H_

#include <torch/torch.h>

#include <string>

#include "core/pt_file.h"
#include "gtest/gtest.h"

namespace carnet::models {

inline TensorDict LoadGolden(const std::string& name) {
  auto dict = LoadTensorDict("external/shared/golden/" + name + ".pt");
  EXPECT_TRUE(dict.ok()) << dict.status();
  return dict.ok() ? *dict : TensorDict{};
}

inline double MaxAbsDiff(const at::Tensor& a, const at::Tensor& b) {
  EXPECT_EQ(a.sizes(), b.sizes());
  if (!a.sizes().equals(b.sizes())) return INFINITY;
  return (a.detach().to(torch::kFloat64) - b.detach().to(torch::kFloat64)).abs().max().item<double>();
}

// SPEC / golden README tolerances.
inline constexpr double kLatentTolerance = 1e-5;
inline constexpr double kImageTolerance = 1e-4;

}  // namespace carnet::models

#endif  // CARNET_MODELS_GOLDEN_TESTING_H_
