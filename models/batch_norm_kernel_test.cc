#include "models/batch_norm_kernel.h"

#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

#include "core/cpu_isa.h"
#include "gtest/gtest.h"

namespace carnet::models::bn_kernel {
namespace {

// Random inputs of a run whose length is no multiple of any vector width.
struct Inputs {
  explicit Inputs(int64_t n) : x(n), dy(n), scale(n), shift(n), mean(n), k1(n), k2(n), k3(n) {
    std::mt19937 rng(7);
    std::normal_distribution<float> normal(0.0f, 1.0f);
    for (int64_t j = 0; j < n; ++j) {
      x[j] = normal(rng);
      dy[j] = normal(rng);
      scale[j] = 1.0f + 0.1f * normal(rng);
      shift[j] = 0.1f * normal(rng);
      mean[j] = 0.05f * normal(rng);
      k1[j] = normal(rng);
      k2[j] = normal(rng);
      k3[j] = normal(rng);
    }
  }
  std::vector<float> x, dy, scale, shift, mean, k1, k2, k3;
};

// Everything one variant computes on `in`, as bytes.
std::vector<uint8_t> RunAll(const Loops& loops, const Inputs& in, bool relu) {
  const int64_t n = static_cast<int64_t>(in.x.size());
  std::vector<double> sums(4 * n, 0.25);  // accumulators start non-zero, as in a second run of a piece
  std::vector<float> y(n), dx(n);
  loops.add_values(in.x.data(), n, sums.data());
  loops.add_squared_deviations(in.x.data(), n, in.mean.data(), sums.data() + n);
  loops.normalize(relu, in.x.data(), n, in.scale.data(), in.shift.data(), y.data());
  const Tiles tiles{in.scale.data(), in.shift.data(), in.mean.data()};
  loops.add_gradient_sums(relu, in.x.data(), in.dy.data(), n, tiles, sums.data() + 2 * n, sums.data() + 3 * n);
  const float* k[3] = {in.k1.data(), in.k2.data(), in.k3.data()};
  loops.input_gradient(relu, in.x.data(), in.dy.data(), n, tiles, k, dx.data());
  std::vector<uint8_t> bytes(sums.size() * sizeof(double) + 2 * n * sizeof(float));
  std::memcpy(bytes.data(), sums.data(), sums.size() * sizeof(double));
  std::memcpy(bytes.data() + sums.size() * sizeof(double), y.data(), n * sizeof(float));
  std::memcpy(bytes.data() + sums.size() * sizeof(double) + n * sizeof(float), dx.data(), n * sizeof(float));
  return bytes;
}

TEST(BatchNormKernelTest, EveryVariantGivesTheBaselinesBits) {
  const std::vector<KernelVariant> variants = RunnableKernelVariants();
  if (variants.size() < 2) GTEST_SKIP() << "only the baseline runs here (or CARNET_MAX_CPU_ISA caps it)";
  for (KernelVariant variant : variants) {
    for (int64_t n : {1, 7, 16, 255, 256, 257, 1021}) {
      const Inputs in(n);
      for (bool relu : {false, true}) {
        EXPECT_EQ(RunAll(LoopsFor(variant), in, relu), RunAll(LoopsFor(KernelVariant::kGeneric), in, relu))
            << KernelVariantName(variant) << ", n = " << n << ", relu = " << relu;
      }
    }
  }
}

TEST(BatchNormKernelTest, TheLoopsComputeWhatTheySay) {
  const Inputs in(5);
  const Loops& loops = LoopsFor(BestKernelVariant());
  std::vector<double> sum(5, 0.0), sum_dz(5, 0.0), sum_dz_x(5, 0.0);
  std::vector<float> y(5), dx(5);
  loops.add_values(in.x.data(), 5, sum.data());
  loops.normalize(true, in.x.data(), 5, in.scale.data(), in.shift.data(), y.data());
  const Tiles tiles{in.scale.data(), in.shift.data(), in.mean.data()};
  loops.add_gradient_sums(true, in.x.data(), in.dy.data(), 5, tiles, sum_dz.data(), sum_dz_x.data());
  const float* k[3] = {in.k1.data(), in.k2.data(), in.k3.data()};
  loops.input_gradient(true, in.x.data(), in.dy.data(), 5, tiles, k, dx.data());
  for (int j = 0; j < 5; ++j) {
    const float z = in.x[j] * in.scale[j] + in.shift[j];
    const float dz = z > 0.0f ? in.dy[j] : 0.0f;
    EXPECT_EQ(sum[j], static_cast<double>(in.x[j]));
    EXPECT_EQ(y[j], z > 0.0f ? z : 0.0f);
    EXPECT_EQ(sum_dz[j], static_cast<double>(dz));
    EXPECT_EQ(sum_dz_x[j], static_cast<double>(dz) * (static_cast<double>(in.x[j]) - static_cast<double>(in.mean[j])));
    EXPECT_EQ(dx[j], in.k1[j] * dz + in.k2[j] * (in.x[j] - in.mean[j]) + in.k3[j]);
  }
}

}  // namespace
}  // namespace carnet::models::bn_kernel
