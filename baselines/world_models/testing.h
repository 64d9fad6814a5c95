// Small fixtures for the World Models tests: a 32x32 architecture (declared
// in the SPEC 1.1 notation like every other one) and deterministic images of
// a bright square, so tests run in seconds on a CPU.
#ifndef CARNET_BASELINES_WORLD_MODELS_TESTING_H_
#define CARNET_BASELINES_WORLD_MODELS_TESTING_H_

#include <cstdint>

#include <ATen/core/Tensor.h>

#include "models/architecture.h"

#define ASSERT_OK_AND_ASSIGN_WM(lhs, expr)                             \
  auto CARNET_WM_CONCAT_(statusor_, __LINE__) = (expr);                \
  ASSERT_TRUE(CARNET_WM_CONCAT_(statusor_, __LINE__).ok())             \
      << CARNET_WM_CONCAT_(statusor_, __LINE__).status().ToString();   \
  lhs = std::move(CARNET_WM_CONCAT_(statusor_, __LINE__)).value()
#define CARNET_WM_CONCAT_INNER_(a, b) a##b
#define CARNET_WM_CONCAT_(a, b) CARNET_WM_CONCAT_INNER_(a, b)

namespace carnet::world_models {

// 32x32 input, latent 16: four stride-2 stages (32, 16, 8, 4 -> 1).
models::Architecture TinyArchitecture();

// n images (n, 1, 32, 32) in [0, 1]: an 8x8 square at a position and
// brightness set by the index, on a faint horizontal gradient.
at::Tensor TinyImages(int64_t n);

// b windows of t frames (b, t, 1, 32, 32): the square moves by (1 + i % 3)
// pixels per frame to the right in window i, starting at row 4 * (i % 5).
at::Tensor TinyWindows(int64_t b, int64_t t);

}  // namespace carnet::world_models

#endif  // CARNET_BASELINES_WORLD_MODELS_TESTING_H_
