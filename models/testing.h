// The models package's test helpers (core/testing.h has the shared ones):
// the golden fixtures (testdata/golden, data dep //testdata/golden).
#ifndef CARNET_MODELS_TESTING_H_
#define CARNET_MODELS_TESTING_H_

#include <torch/types.h>

#include <string>

#include "core/golden_tolerance.h"
#include "core/pt_file.h"
#include "gtest/gtest.h"

namespace carnet::models {

inline TensorDict LoadGolden(const std::string& name) {
  auto dict = LoadTensorDict("testdata/golden/" + name + ".pt");
  EXPECT_TRUE(dict.ok()) << dict.status();
  return dict.ok() ? *dict : TensorDict{};
}

inline double MaxAbsDiff(const at::Tensor& a, const at::Tensor& b) {
  EXPECT_EQ(a.sizes(), b.sizes());
  if (!a.sizes().equals(b.sizes())) return INFINITY;
  return (a.detach().to(torch::kFloat64) - b.detach().to(torch::kFloat64)).abs().max().item<double>();
}

// The golden README's tolerances (core/golden_tolerance.h says why).
inline constexpr double kLatentTolerance = kEvalValue.bound;
inline constexpr double kImageTolerance = kEvalImage.bound;
inline constexpr double kTrainLatentTolerance = kTrainLatent.bound;
inline constexpr double kTrainImageTolerance = kTrainImage.bound;

}  // namespace carnet::models

#endif  // CARNET_MODELS_TESTING_H_
