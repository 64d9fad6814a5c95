// The straightforward MS-SSIM: pytorch_msssim's computation in torch ops,
// differentiated by autograd. The fast implementation is tested against it.
#include <ATen/ATen.h>

#include <vector>

#include "losses/ms_ssim.h"
#include "losses/ms_ssim_internal.h"

namespace carnet::losses::internal {
namespace {

// Separable valid Gaussian filter per channel: along H, then along W.
at::Tensor Filter(const at::Tensor& z, const at::Tensor& taps) {
  const int64_t channels = z.size(1);
  const int64_t window = taps.size(0);
  const at::Tensor along_h = taps.view({1, 1, window, 1}).repeat({channels, 1, 1, 1});
  const at::Tensor along_w = taps.view({1, 1, 1, window}).repeat({channels, 1, 1, 1});
  const std::vector<int64_t> one = {1, 1}, none = {0, 0};
  const at::Tensor h = at::conv2d(z, along_h, {}, one, none, one, channels);
  return at::conv2d(h, along_w, {}, one, none, one, channels);
}

struct LevelValues {
  at::Tensor ssim;  // (N,C) mean of the SSIM map
  at::Tensor cs;    // (N,C) mean of the contrast-structure map
};

LevelValues Level(const at::Tensor& x, const at::Tensor& y, const at::Tensor& taps, double c1,
                  double c2) {
  const at::Tensor mu_x = Filter(x, taps);
  const at::Tensor mu_y = Filter(y, taps);
  const at::Tensor mu_xx = mu_x.pow(2);
  const at::Tensor mu_yy = mu_y.pow(2);
  const at::Tensor mu_xy = mu_x * mu_y;
  const at::Tensor sigma_xx = Filter(x * x, taps) - mu_xx;
  const at::Tensor sigma_yy = Filter(y * y, taps) - mu_yy;
  const at::Tensor sigma_xy = Filter(x * y, taps) - mu_xy;
  const at::Tensor cs_map = (2 * sigma_xy + c2) / (sigma_xx + sigma_yy + c2);
  const at::Tensor ssim_map = ((2 * mu_xy + c1) / (mu_xx + mu_yy + c1)) * cs_map;
  return {ssim_map.flatten(2).mean(-1), cs_map.flatten(2).mean(-1)};
}

// relu(v)^w with the gradient guard of ms_ssim.h: below kMsSsimPowGuard the
// value is exact and the gradient is 0.
at::Tensor GuardedPow(const at::Tensor& v, double w) {
  const at::Tensor r = at::relu(v);
  const at::Tensor live = at::clamp_min(r, kMsSsimPowGuard).pow(w);
  return at::where(r >= kMsSsimPowGuard, live, r.detach().pow(w));
}

double C1(const MsSsimOptions& o) { return (0.01 * o.data_range) * (0.01 * o.data_range); }
double C2(const MsSsimOptions& o) { return (0.03 * o.data_range) * (0.03 * o.data_range); }

}  // namespace

at::Tensor GaussianTaps(int window, double sigma) {
  at::Tensor coords = at::arange(window, at::kFloat) - (window / 2);
  at::Tensor g = at::exp(-(coords * coords) / (2 * sigma * sigma));
  return g / g.sum();
}

at::Tensor ReferenceMsSsim(const at::Tensor& x, const at::Tensor& y, const MsSsimOptions& options) {
  const at::Tensor taps = GaussianTaps(options.window, options.sigma).to(x.scalar_type());
  const std::vector<double> weights = MsSsimLevelWeights(options.levels);
  std::vector<at::Tensor> terms;
  at::Tensor xl = x, yl = y;
  for (int level = 0; level < options.levels; ++level) {
    const LevelValues values = Level(xl, yl, taps, C1(options), C2(options));
    const bool last = level == options.levels - 1;
    terms.push_back(GuardedPow(last ? values.ssim : values.cs, weights[level]));
    if (!last) {
      const std::vector<int64_t> padding = {xl.size(2) % 2, xl.size(3) % 2};
      xl = at::avg_pool2d(xl, 2, 2, padding);
      yl = at::avg_pool2d(yl, 2, 2, padding);
    }
  }
  return at::stack(terms, 0).prod(0).mean(1);
}

at::Tensor ReferenceSsim(const at::Tensor& x, const at::Tensor& y, const MsSsimOptions& options) {
  const at::Tensor taps = GaussianTaps(options.window, options.sigma).to(x.scalar_type());
  return Level(x, y, taps, C1(options), C2(options)).ssim.mean(1);
}

}  // namespace carnet::losses::internal
