#include "baselines/world_models/testing.h"

#include <torch/types.h>

namespace carnet::world_models {
namespace {

at::Tensor Square(int64_t row, int64_t col, float brightness) {
  at::Tensor image = torch::linspace(0.0, 0.2, 32).view({1, 32}).expand({32, 32}).clone();
  image.slice(0, row, row + 8).slice(1, col, col + 8).fill_(brightness);
  return image.view({1, 32, 32});
}

}  // namespace

models::Architecture TinyArchitecture() {
  auto arch = models::ParseArchitecture(R"(name: tiny_32_16
input: 32
enc: C(1>4,3,2,1) BN4 R C(4>8,3,2,1) BN8 R C(8>16,3,2,1) BN16 R C(16>16,3,2,0) BN16 R
dec: T(16>16,3,2,0,1) BN16 R T(16>8,3,2,1,1) BN8 R T(8>4,3,2,1,1) BN4 R T(4>1,3,2,1,1) BN1 R
)",
                                        "world_models/testing.cc");
  TORCH_CHECK(arch.ok(), arch.status().ToString());
  return *std::move(arch);
}

at::Tensor TinyImages(int64_t n) {
  std::vector<at::Tensor> images;
  for (int64_t i = 0; i < n; ++i) {
    images.push_back(Square(3 * (i % 7), (5 * i) % 24, 0.6f + 0.05f * (i % 8)));
  }
  return torch::stack(images);
}

at::Tensor TinyWindows(int64_t b, int64_t t) {
  std::vector<at::Tensor> windows;
  for (int64_t i = 0; i < b; ++i) {
    std::vector<at::Tensor> frames;
    for (int64_t f = 0; f < t; ++f) frames.push_back(Square(4 * (i % 5), (2 * i + (1 + i % 3) * f) % 24, 0.9f));
    windows.push_back(torch::stack(frames));
  }
  return torch::stack(windows);
}

}  // namespace carnet::world_models
