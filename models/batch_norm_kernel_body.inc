// The batch-norm loops, included once per instruction set with
// CARNET_KERNEL_NS naming the variant (batch_norm_kernel.h). Separate
// restrict pointers and no branches, so that they vectorise.
#include <cstdint>

#include "models/batch_norm_kernel.h"
#include "models/batch_norm_kernel_variants.h"

namespace carnet::models::bn_kernel::CARNET_KERNEL_NS {
namespace {

void AddValues(const float* __restrict x, int64_t n, double* __restrict sum) {
  for (int64_t j = 0; j < n; ++j) sum[j] += x[j];
}

void AddSquaredDeviations(const float* __restrict x, int64_t n, const float* __restrict mean,
                          double* __restrict sum) {
  for (int64_t j = 0; j < n; ++j) {
    const float d = x[j] - mean[j];
    sum[j] += d * d;
  }
}

template <bool kRelu>
void Normalize(const float* __restrict x, int64_t n, const float* __restrict scale, const float* __restrict shift,
               float* __restrict y) {
  for (int64_t j = 0; j < n; ++j) {
    const float z = x[j] * scale[j] + shift[j];
    y[j] = kRelu ? (z > 0.0f ? z : 0.0f) : z;
  }
}

template <bool kRelu>
void AddGradientSums(const float* __restrict x, const float* __restrict dy, int64_t n, const Tiles& t,
                     double* __restrict sum_dz, double* __restrict sum_dz_x) {
  const float* __restrict scale = t.scale;
  const float* __restrict shift = t.shift;
  const float* __restrict mean = t.mean;
  // Two loops per chunk, the ReLU's select in float, then the sums in double:
  // in one loop the mix of the select and the widening keeps GCC scalar.
  constexpr int64_t kChunk = 256;
  float dz[kChunk];
  for (int64_t base = 0; base < n; base += kChunk) {
    const int64_t m = n - base < kChunk ? n - base : kChunk;
    for (int64_t j = 0; j < m; ++j) {
      const int64_t i = base + j;
      const float g = dy[i];  // loaded unconditionally: a conditional load would keep the loop scalar
      dz[j] = kRelu ? (x[i] * scale[i] + shift[i] > 0.0f ? g : 0.0f) : g;
    }
    for (int64_t j = 0; j < m; ++j) {
      const int64_t i = base + j;
      sum_dz[i] += dz[j];
      sum_dz_x[i] += static_cast<double>(dz[j]) * (static_cast<double>(x[i]) - static_cast<double>(mean[i]));
    }
  }
}

// dx = k1 dz + k2 (x - mean) + k3.
template <bool kRelu>
void InputGradient(const float* __restrict x, const float* __restrict dy, int64_t n, const Tiles& t,
                   const float* const k[3], float* __restrict dx) {
  const float* __restrict scale = t.scale;
  const float* __restrict shift = t.shift;
  const float* __restrict mean = t.mean;
  const float* __restrict k1 = k[0];
  const float* __restrict k2 = k[1];
  const float* __restrict k3 = k[2];
  for (int64_t j = 0; j < n; ++j) {
    const float g = dy[j];  // as in AddGradientSums
    const float dz = kRelu ? (x[j] * scale[j] + shift[j] > 0.0f ? g : 0.0f) : g;
    dx[j] = k1[j] * dz + k2[j] * (x[j] - mean[j]) + k3[j];
  }
}

}  // namespace

void NormalizeAny(bool relu, const float* x, int64_t n, const float* scale, const float* shift, float* y) {
  relu ? Normalize<true>(x, n, scale, shift, y) : Normalize<false>(x, n, scale, shift, y);
}
void AddGradientSumsAny(bool relu, const float* x, const float* dy, int64_t n, const Tiles& t, double* sum_dz,
                        double* sum_dz_x) {
  relu ? AddGradientSums<true>(x, dy, n, t, sum_dz, sum_dz_x) : AddGradientSums<false>(x, dy, n, t, sum_dz, sum_dz_x);
}
void InputGradientAny(bool relu, const float* x, const float* dy, int64_t n, const Tiles& t, const float* const k[3],
                      float* dx) {
  relu ? InputGradient<true>(x, dy, n, t, k, dx) : InputGradient<false>(x, dy, n, t, k, dx);
}

extern const Loops kLoops = {AddValues, AddSquaredDeviations, NormalizeAny, AddGradientSumsAny, InputGradientAny};

}  // namespace carnet::models::bn_kernel::CARNET_KERNEL_NS
