// The fast MS-SSIM: the plane kernel (ms_ssim_kernel.h) run over a batch with
// at::parallel_for, wrapped in a custom autograd function. Each plane is
// computed by one thread from its inputs alone, so results are bitwise the
// same for any thread count. When a gradient will be wanted, the forward
// pass already computes d(score)/d(input) per plane (it costs one more sweep
// over data already in cache); backward only scales it by the incoming
// gradient.
#include <ATen/ATen.h>
#include <ATen/Parallel.h>
#include <torch/csrc/autograd/custom_function.h>

#include <vector>

#include "losses/ms_ssim.h"
#include "losses/ms_ssim_internal.h"
#include "losses/ms_ssim_kernel.h"

namespace carnet::losses::internal {
namespace {

using torch::autograd::AutogradContext;
using torch::autograd::variable_list;

// Kernel parameters with the storage they point to.
struct KernelSetup {
  std::vector<float> taps;
  std::vector<double> weights;
  kernel::KernelParams params;

  KernelSetup(const MsSsimOptions& options, bool single_scale) {
    const at::Tensor t = GaussianTaps(options.window, options.sigma).contiguous();
    taps.assign(t.data_ptr<float>(), t.data_ptr<float>() + t.numel());
    weights = MsSsimLevelWeights(options.levels);
    params.levels = options.levels;
    params.window = options.window;
    params.taps = taps.data();
    params.c1 = static_cast<float>((0.01 * options.data_range) * (0.01 * options.data_range));
    params.c2 = static_cast<float>((0.03 * options.data_range) * (0.03 * options.data_range));
    params.weights = weights.data();
    params.pow_guard = kMsSsimPowGuard;
    params.single_scale = single_scale;
  }
};

// Per-image scores (N, float32), the mean of the planes' scores; where
// grad_x / grad_y are given they receive d(plane score)/d(input) per plane.
at::Tensor Scores(const kernel::KernelParams& params, const at::Tensor& x, const at::Tensor& y,
                  at::Tensor* grad_x, at::Tensor* grad_y) {
  const int64_t n = x.size(0), c = x.size(1), h = x.size(2), w = x.size(3);
  const float* xp = x.data_ptr<float>();
  const float* yp = y.data_ptr<float>();
  float* gxp = nullptr;
  float* gyp = nullptr;
  if (grad_x != nullptr) {
    *grad_x = at::empty_like(x);
    gxp = grad_x->data_ptr<float>();
  }
  if (grad_y != nullptr) {
    *grad_y = at::empty_like(y);
    gyp = grad_y->data_ptr<float>();
  }
  std::vector<double> plane_scores(n * c);
  const int64_t plane = h * w;
  at::parallel_for(0, n * c, 1, [&](int64_t begin, int64_t end) {
    std::vector<float> scratch(kernel::ScratchFloats(params, h, w));
    for (int64_t p = begin; p < end; ++p) {
      plane_scores[p] = kernel::PlaneScore(params, xp + p * plane, yp + p * plane, h, w,
                                           gxp != nullptr ? gxp + p * plane : nullptr,
                                           gyp != nullptr ? gyp + p * plane : nullptr,
                                           scratch.data());
    }
  });
  at::Tensor scores = at::empty({n}, x.options());
  float* sp = scores.data_ptr<float>();
  for (int64_t i = 0; i < n; ++i) {
    double sum = 0;
    for (int64_t j = 0; j < c; ++j) sum += plane_scores[i * c + j];
    sp[i] = static_cast<float>(sum / c);
  }
  return scores;
}

class FastScoreFunction : public torch::autograd::Function<FastScoreFunction> {
 public:
  static at::Tensor forward(AutogradContext* ctx, const at::Tensor& x, const at::Tensor& y,
                            const kernel::KernelParams* params) {
    const bool want_x = x.requires_grad(), want_y = y.requires_grad();
    at::Tensor grad_x, grad_y;
    at::Tensor scores = Scores(*params, x.contiguous(), y.contiguous(),
                               want_x ? &grad_x : nullptr, want_y ? &grad_y : nullptr);
    ctx->saved_data["want_x"] = want_x;
    ctx->saved_data["want_y"] = want_y;
    if (want_x) ctx->saved_data["grad_x"] = grad_x;
    if (want_y) ctx->saved_data["grad_y"] = grad_y;
    return scores;
  }

  static variable_list backward(AutogradContext* ctx, variable_list grad_outputs) {
    const at::Tensor& g = grad_outputs[0];  // (N)
    auto scaled = [&](const char* want, const char* key) {
      if (!ctx->saved_data[want].toBool()) return at::Tensor();
      const at::Tensor plane_grad = ctx->saved_data[key].toTensor();
      // An image's score is the mean over its channels' planes.
      const at::Tensor scale = g.to(plane_grad.scalar_type()) / plane_grad.size(1);
      return plane_grad * scale.view({-1, 1, 1, 1});
    };
    return {scaled("want_x", "grad_x"), scaled("want_y", "grad_y"), at::Tensor()};
  }
};

at::Tensor FastScore(const at::Tensor& x, const at::Tensor& y, const MsSsimOptions& options,
                     bool single_scale) {
  TORCH_CHECK(FastApplies(x, y),
              "MsSsim: the fast implementation needs float32 CPU inputs, got ",
              c10::toString(x.scalar_type()), " on ", x.device().str());
  const KernelSetup setup(options, single_scale);
  if (at::GradMode::is_enabled() && (x.requires_grad() || y.requires_grad())) {
    return FastScoreFunction::apply(x, y, &setup.params);
  }
  return Scores(setup.params, x.contiguous(), y.contiguous(), nullptr, nullptr);
}

}  // namespace

bool FastApplies(const at::Tensor& x, const at::Tensor& y) {
  return x.scalar_type() == at::kFloat && y.scalar_type() == at::kFloat && x.device().is_cpu() &&
         y.device().is_cpu();
}

at::Tensor FastMsSsim(const at::Tensor& x, const at::Tensor& y, const MsSsimOptions& options) {
  return FastScore(x, y, options, /*single_scale=*/false);
}

at::Tensor FastSsim(const at::Tensor& x, const at::Tensor& y, const MsSsimOptions& options) {
  return FastScore(x, y, options, /*single_scale=*/true);
}

}  // namespace carnet::losses::internal
