// How blurry a reconstruction is, by measures no image loss trains on: how
// much of its target's high-frequency (gradient) energy it keeps.
//
// Gradients are forward differences, gx = x[i, j+1] - x[i, j] and
// gy = x[i+1, j] - x[i, j], on the (H-1)x(W-1) pixels that have both; means
// run over those pixels and the channels; everything is float64 (torch ops,
// deterministic for a fixed thread count) and not differentiable: these are
// metrics, not losses. Per image, with eps = kSharpnessEpsilon:
//
//   SharpnessRatio(x, y)         = (mean(gx(x) gx(y) + gy(x) gy(y)) + eps) / (mean(gx(y)^2 + gy(y)^2) + eps)
//   GradientMagnitudeRatio(x, y) = (mean |grad x| + eps) / (mean |grad y| + eps)
//
// SharpnessRatio is the share of the target's gradient energy that the
// reconstruction reproduces in place: 1 for the target itself; below 1 for
// a blurred one (a Gaussian blur is a filter with gains in (0, 1], so it
// keeps a fraction of every frequency's energy, the less the higher the
// frequency) or one of lower contrast (MSE's regression to the mean does
// both); edges in the wrong place count as lost. Artifacts uncorrelated with
// the target's edges (noise, a decoder's checkerboard) add nothing to it.
// GradientMagnitudeRatio, the plain ratio of the two images' gradient
// energies, counts those artifacts as sharpness: the cpu profile's 64x64
// MS-SSIM autoencoders (the sample strips in reports/results/cpu, 25cdf52)
// score 3.9-6.4 by it, from a pixel checkerboard over blurred edges, where
// SharpnessRatio gives them 0.18-0.26. It is reported beside SharpnessRatio,
// which alone measures blur.
#ifndef CARNET_LOSSES_SHARPNESS_H_
#define CARNET_LOSSES_SHARPNESS_H_

#include <ATen/core/Tensor.h>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace carnet::losses {

// Keeps a flat target finite: a flat reconstruction of it scores 1. A single
// one-grey-level (1/255) edge across a 64x64 frame has a mean squared
// gradient of about 2.5e-7, so on real frames it changes nothing.
inline constexpr double kSharpnessEpsilon = 1e-12;

// OK for a floating (N,C,H,W) tensor with N, C >= 1 and H, W >= 2; otherwise
// InvalidArgument naming the argument and its shape or type.
absl::Status CheckSharpnessInput(const at::Tensor& images, const char* what);

// mean |grad| per image: (N,C,H,W) -> (N), float64, on the input's device.
absl::StatusOr<at::Tensor> MeanGradientMagnitude(const at::Tensor& images);

// The ratios above per image, (N) float64. x and target must have the same shape.
absl::StatusOr<at::Tensor> SharpnessRatio(const at::Tensor& x, const at::Tensor& target);
absl::StatusOr<at::Tensor> GradientMagnitudeRatio(const at::Tensor& x, const at::Tensor& target);

}  // namespace carnet::losses

#endif  // CARNET_LOSSES_SHARPNESS_H_
