// The loops of models/fast_layers' batch norm (+ ReLU) over one run of its
// flat array, compiled once for the build's baseline instruction set, once
// for AVX2 and once for AVX-512 (picked at run time, capped by
// CARNET_MAX_CPU_ISA: core/cpu_isa.h). Every loop is elementwise, or sums
// into one accumulator per position in the same order, and FMA contraction
// is off: every variant gives the same bits. Plain C++ on raw pointers (no torch).
#ifndef CARNET_MODELS_BATCH_NORM_KERNEL_H_
#define CARNET_MODELS_BATCH_NORM_KERNEL_H_

#include <cstdint>

#include "core/cpu_isa.h"

namespace carnet::models::bn_kernel {

// Per-channel constants tiled over the run's positions.
struct Tiles {
  const float* scale;
  const float* shift;
  const float* mean;
};

// One variant's loops. Index j is also the index into the tiles (from the
// run's first position). z = x * scale + shift, then the ReLU when `relu`:
// the same float operations forward and backward, so the ReLU mask is
// recomputed exactly.
struct Loops {
  // sum[j] += x[j]
  void (*add_values)(const float* x, int64_t n, double* sum);
  // sum[j] += (x[j] - mean[j])^2, the difference and square in float
  void (*add_squared_deviations)(const float* x, int64_t n, const float* mean, double* sum);
  // y = z, or relu(z)
  void (*normalize)(bool relu, const float* x, int64_t n, const float* scale, const float* shift, float* y);
  // dz = dy through the ReLU; sum_dz[j] += dz, sum_dz_x[j] += dz (x - mean) in double
  void (*add_gradient_sums)(bool relu, const float* x, const float* dy, int64_t n, const Tiles& t, double* sum_dz,
                            double* sum_dz_x);
  // dx = k1 dz + k2 (x - mean) + k3
  void (*input_gradient)(bool relu, const float* x, const float* dy, int64_t n, const Tiles& t,
                         const float* const k[3], float* dx);
};

// The loops of `variant` (core/cpu_isa.h; BestKernelVariant() for this CPU).
const Loops& LoopsFor(KernelVariant variant);

}  // namespace carnet::models::bn_kernel

#endif  // CARNET_MODELS_BATCH_NORM_KERNEL_H_
