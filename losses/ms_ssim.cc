#include "losses/ms_ssim.h"

#include <ATen/ATen.h>

#include <algorithm>
#include <numeric>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "losses/ms_ssim_internal.h"

namespace carnet::losses {
namespace {

std::string ShapeString(const at::Tensor& t) { return absl::StrJoin(t.sizes(), "x"); }

void ThrowIfInvalid(const at::Tensor& x, const at::Tensor& y, const MsSsimOptions& options) {
  const absl::Status status = CheckMsSsimInputs(x, y, options);
  TORCH_CHECK(status.ok(), std::string(status.message()));
}

bool UseFast(const at::Tensor& x, const at::Tensor& y, const MsSsimOptions& options) {
  switch (options.implementation) {
    case MsSsimImplementation::kReference:
      return false;
    case MsSsimImplementation::kFast:
      return true;  // FastMsSsim rejects inputs it cannot take
    case MsSsimImplementation::kAuto:
      break;
  }
  return internal::FastApplies(x, y);
}

}  // namespace

std::vector<double> MsSsimLevelWeights(int levels) {
  TORCH_CHECK(levels >= 1 && levels <= 5, "MsSsimLevelWeights: levels = ", levels,
              " is outside 1..5");
  // SPEC's five weights are used as published (they sum to 1.0001, as in
  // pytorch_msssim); a shorter pyramid renormalises its share to sum 1.
  std::vector<double> w(kMsSsimWeights, kMsSsimWeights + levels);
  if (levels < 5) {
    const double sum = std::accumulate(w.begin(), w.end(), 0.0);
    for (double& v : w) v /= sum;
  }
  return w;
}

int MaxLevelsFor(int64_t height, int64_t width, int window) {
  const int64_t side = std::min(height, width);
  for (int levels = 5; levels >= 1; --levels) {
    if (side > static_cast<int64_t>(window - 1) << (levels - 1)) return levels;
  }
  return 0;
}

absl::Status CheckMsSsimInputs(const at::Tensor& x, const at::Tensor& y,
                               const MsSsimOptions& options) {
  if (!x.defined() || !y.defined()) return absl::InvalidArgumentError("MsSsim: undefined input");
  if (x.dim() != 4 || x.sizes() != y.sizes()) {
    return absl::InvalidArgumentError(absl::StrCat("MsSsim: inputs must both be (N,C,H,W), got x ",
                                                   ShapeString(x), " and y ", ShapeString(y)));
  }
  if (!at::isFloatingType(x.scalar_type()) || x.scalar_type() != y.scalar_type() ||
      x.device() != y.device()) {
    return absl::InvalidArgumentError(
        absl::StrCat("MsSsim: inputs must share one floating type and device, got x ",
                     std::string(c10::toString(x.scalar_type())), " on ", x.device().str(),
                     " and y ", std::string(c10::toString(y.scalar_type())), " on ",
                     y.device().str()));
  }
  if (options.window < 1 || options.window % 2 == 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("MsSsim: options.window = ", options.window, " must be odd and positive"));
  }
  if (!(options.sigma > 0) || !(options.data_range > 0)) {
    return absl::InvalidArgumentError(absl::StrCat("MsSsim: options.sigma = ", options.sigma,
                                                   " and options.data_range = ",
                                                   options.data_range, " must be positive"));
  }
  if (options.levels < 1 || options.levels > 5) {
    return absl::InvalidArgumentError(
        absl::StrCat("MsSsim: options.levels = ", options.levels, " is outside 1..5"));
  }
  const int max_levels = MaxLevelsFor(x.size(2), x.size(3), options.window);
  if (options.levels > max_levels) {
    return absl::InvalidArgumentError(absl::StrCat(
        "MsSsim: options.levels = ", options.levels, " needs the shortest image side to exceed ",
        static_cast<int64_t>(options.window - 1) << (options.levels - 1), ", but the images are ",
        x.size(2), "x", x.size(3), " (MaxLevelsFor gives ", max_levels, ")"));
  }
  return absl::OkStatus();
}

at::Tensor MsSsim(const at::Tensor& x, const at::Tensor& y, const MsSsimOptions& options) {
  ThrowIfInvalid(x, y, options);
  return UseFast(x, y, options) ? internal::FastMsSsim(x, y, options)
                                : internal::ReferenceMsSsim(x, y, options);
}

at::Tensor Ssim(const at::Tensor& x, const at::Tensor& y, const MsSsimOptions& options) {
  MsSsimOptions one_level = options;
  one_level.levels = 1;
  ThrowIfInvalid(x, y, one_level);
  return UseFast(x, y, one_level) ? internal::FastSsim(x, y, one_level)
                                  : internal::ReferenceSsim(x, y, one_level);
}

at::Tensor MsSsimLoss(const at::Tensor& x, const at::Tensor& y, const MsSsimOptions& options) {
  return 1 - MsSsim(x, y, options).mean();
}

}  // namespace carnet::losses
