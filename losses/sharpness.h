// How blurry a reconstruction is, by a measure no image loss trains on: the
// ratio of its high-frequency energy to its target's.
//
// An image's sharpness is its mean gradient magnitude: forward differences
// gx = x[i, j+1] - x[i, j] and gy = x[i+1, j] - x[i, j] on the (H-1)x(W-1)
// pixels that have both, |grad| = sqrt(gx^2 + gy^2), averaged over those
// pixels and the channels. The ratio of a reconstruction x to its target y is
//
//   (G(x) + kSharpnessEpsilon) / (G(y) + kSharpnessEpsilon)
//
// per image: 1 for the target itself, below 1 for a blurred reconstruction
// (blur removes gradient energy; MSE's regression to the mean does), above 1
// for added high-frequency content (noise, ringing). It is invariant to a
// constant offset and to a common scale of both images, so it compares
// reconstructions across image losses and datasets. Computed in float64 with
// torch ops (deterministic for a fixed thread count); not differentiable by
// design: it is a metric, not a loss.
#ifndef CARNET_LOSSES_SHARPNESS_H_
#define CARNET_LOSSES_SHARPNESS_H_

#include <ATen/core/Tensor.h>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace carnet::losses {

// Keeps a flat target (G = 0) finite: a flat reconstruction of it scores 1.
// Far below one 8-bit grey level (1/255): on a textured frame (G of order
// 1e-2) it moves the ratio by about 1e-4 of itself.
inline constexpr double kSharpnessEpsilon = 1e-6;

// OK for a floating (N,C,H,W) tensor with N, C >= 1 and H, W >= 2; otherwise
// InvalidArgument naming the argument and its shape or type.
absl::Status CheckSharpnessInput(const at::Tensor& images, const char* what);

// G per image: (N,C,H,W) -> (N), float64, on the input's device.
absl::StatusOr<at::Tensor> MeanGradientMagnitude(const at::Tensor& images);

// The ratio per image, (N) float64. x and target must have the same shape.
absl::StatusOr<at::Tensor> SharpnessRatio(const at::Tensor& x, const at::Tensor& target);

}  // namespace carnet::losses

#endif  // CARNET_LOSSES_SHARPNESS_H_
