#include "losses/sharpness.h"

#include <ATen/ATen.h>

#include <string>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace carnet::losses {
namespace {

// (gx, gy) on the (H-1)x(W-1) pixels with both neighbours, in float64.
std::pair<at::Tensor, at::Tensor> Gradients(const at::Tensor& images) {
  using at::indexing::None;
  using at::indexing::Slice;
  const at::Tensor x = images.detach().to(at::kDouble);
  const at::Tensor corner = x.index({Slice(), Slice(), Slice(None, -1), Slice(None, -1)});
  return {x.index({Slice(), Slice(), Slice(None, -1), Slice(1, None)}) - corner,
          x.index({Slice(), Slice(), Slice(1, None), Slice(None, -1)}) - corner};
}

at::Tensor PerImageMean(const at::Tensor& t) { return t.flatten(1).mean(1); }

absl::Status CheckPair(const at::Tensor& x, const at::Tensor& target) {
  if (absl::Status s = CheckSharpnessInput(x, "x"); !s.ok()) return s;
  if (absl::Status s = CheckSharpnessInput(target, "target"); !s.ok()) return s;
  if (x.sizes() != target.sizes()) {
    return absl::InvalidArgumentError(absl::StrCat("SharpnessRatio: x has shape ", absl::StrJoin(x.sizes(), "x"),
                                                   ", target ", absl::StrJoin(target.sizes(), "x")));
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status CheckSharpnessInput(const at::Tensor& images, const char* what) {
  if (!images.defined()) return absl::InvalidArgumentError(absl::StrCat("SharpnessRatio: ", what, " is undefined"));
  if (images.dim() != 4) {
    return absl::InvalidArgumentError(absl::StrCat("SharpnessRatio: ", what, " must be (N,C,H,W), got shape ",
                                                   absl::StrJoin(images.sizes(), "x")));
  }
  if (!images.is_floating_point()) {
    return absl::InvalidArgumentError(
        absl::StrCat("SharpnessRatio: ", what, " must be floating, got ", std::string(images.dtype().name())));
  }
  if (images.size(0) < 1 || images.size(1) < 1 || images.size(2) < 2 || images.size(3) < 2) {
    return absl::InvalidArgumentError(absl::StrCat("SharpnessRatio: ", what,
                                                   " needs N, C >= 1 and H, W >= 2, got shape ",
                                                   absl::StrJoin(images.sizes(), "x")));
  }
  return absl::OkStatus();
}

absl::StatusOr<at::Tensor> MeanGradientMagnitude(const at::Tensor& images) {
  if (absl::Status s = CheckSharpnessInput(images, "images"); !s.ok()) return s;
  const auto [gx, gy] = Gradients(images);
  return PerImageMean((gx * gx + gy * gy).sqrt());
}

absl::StatusOr<at::Tensor> SharpnessRatio(const at::Tensor& x, const at::Tensor& target) {
  if (absl::Status s = CheckPair(x, target); !s.ok()) return s;
  const auto [xgx, xgy] = Gradients(x);
  const auto [ygx, ygy] = Gradients(target);
  return (PerImageMean(xgx * ygx + xgy * ygy) + kSharpnessEpsilon) /
         (PerImageMean(ygx * ygx + ygy * ygy) + kSharpnessEpsilon);
}

absl::StatusOr<at::Tensor> GradientMagnitudeRatio(const at::Tensor& x, const at::Tensor& target) {
  if (absl::Status s = CheckPair(x, target); !s.ok()) return s;
  return (MeanGradientMagnitude(x).value() + kSharpnessEpsilon) /
         (MeanGradientMagnitude(target).value() + kSharpnessEpsilon);
}

}  // namespace carnet::losses
