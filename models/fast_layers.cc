#include "models/fast_layers.h"

#include <ATen/Parallel.h>
#include <torch/csrc/autograd/custom_function.h>
#include <torch/torch.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <string>
#include <cmath>
#include <numeric>
#include <vector>

namespace carnet::models {
namespace {

using torch::autograd::AutogradContext;
using torch::autograd::variable_list;

constexpr const char* kLayerNames[] = {"channels_last", "conv_transpose", "batch_norm"};
constexpr int kAllLayers = (1 << 3) - 1;
// On unless CARNET_FAST_LAYERS says otherwise: only the layers that keep the
// golden train-mode fixtures within their 1e-5 tolerance. Channels-last
// convolutions (oneDNN sums in another order) drift to 3e-4 through the
// train-mode batch norms of a batch of 2; the fused batch norm to 1.1e-5.
constexpr int kDefaultLayers = 1 << static_cast<int>(FastLayer::kConvTranspose);

// Bit i: FastLayer i is on.
int DefaultMask() {
  const char* env = std::getenv("CARNET_FAST_LAYERS");
  if (env == nullptr) return kDefaultLayers;
  const std::string list = env;
  int mask = 0;
  for (int i = 0; i < 3; ++i) {
    if (("," + list + ",").find(std::string(",") + kLayerNames[i] + ",") != std::string::npos) mask |= 1 << i;
  }
  return mask;
}

std::atomic<int>& Mask() {
  static std::atomic<int> mask{DefaultMask()};
  return mask;
}

std::vector<int64_t> ToVector(at::IntArrayRef a) { return {a.begin(), a.end()}; }

// y = conv_transpose2d(x, W) is the input-gradient of the convolution
// c(y) = conv2d(y, W) (same stride and padding) evaluated at x, whatever y's
// size, so <y, g> = <x, c(g)>. Hence dL/dx = c(g) and dL/dW is the
// weight-gradient of c at input g with output gradient x: three oneDNN
// convolution passes and no extra arithmetic.
class ConvTranspose2dFunction : public torch::autograd::Function<ConvTranspose2dFunction> {
 public:
  static at::Tensor forward(AutogradContext* ctx, const at::Tensor& x, const at::Tensor& weight,
                            const at::Tensor& bias, std::vector<int64_t> stride, std::vector<int64_t> padding,
                            std::vector<int64_t> output_padding) {
    const int64_t k_h = weight.size(2), k_w = weight.size(3);
    const int64_t out_h = (x.size(2) - 1) * stride[0] - 2 * padding[0] + k_h + output_padding[0];
    const int64_t out_w = (x.size(3) - 1) * stride[1] - 2 * padding[1] + k_w + output_padding[1];
    // Only the shape (and layout) of the convolution's input is read.
    const at::Tensor shape = at::empty({x.size(0), weight.size(1), out_h, out_w},
                                       x.options().memory_format(x.suggest_memory_format()));
    at::Tensor y = std::get<0>(at::convolution_backward(x, shape, weight, c10::nullopt, stride, padding,
                                                        /*dilation=*/{1, 1}, /*transposed=*/false,
                                                        /*output_padding=*/{0, 0}, /*groups=*/1,
                                                        {true, false, false}));
    if (bias.defined()) y.add_(bias.view({1, -1, 1, 1}));
    ctx->save_for_backward({x, weight});
    ctx->saved_data["stride"] = stride;
    ctx->saved_data["padding"] = padding;
    ctx->saved_data["has_bias"] = bias.defined();
    return y;
  }

  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const variable_list saved = ctx->get_saved_variables();
    const at::Tensor& x = saved[0];
    const at::Tensor& weight = saved[1];
    const std::vector<int64_t> stride = ctx->saved_data["stride"].toIntVector();
    const std::vector<int64_t> padding = ctx->saved_data["padding"].toIntVector();
    const at::Tensor g = grads[0].contiguous(x.suggest_memory_format());
    at::Tensor grad_x, grad_w, grad_b;
    if (ctx->needs_input_grad(0)) grad_x = at::conv2d(g, weight, {}, stride, padding);
    if (ctx->needs_input_grad(1)) {
      grad_w = std::get<1>(at::convolution_backward(x, g, weight, c10::nullopt, stride, padding, {1, 1}, false,
                                                    {0, 0}, 1, {false, true, false}));
    }
    if (ctx->saved_data["has_bias"].toBool() && ctx->needs_input_grad(2)) grad_b = g.sum({0, 2, 3});
    return {grad_x, grad_w, grad_b, at::Tensor(), at::Tensor(), at::Tensor()};
  }
};


// ---- Batch norm (+ ReLU) on channels-last data seen as a flat array ----
// Element i of the (N*H*W, C) array belongs to channel i % C. Work is cut
// into pieces of whole periods; a period is a multiple of C and of 16, so
// per-channel constants tiled over one period line up with every period and
// the inner loops over a period vectorise. Pieces do not depend on the
// thread count, and sums are reduced piece by piece in order.
struct FlatLayout {
  int64_t channels, total, period, piece;
  FlatLayout(int64_t c, int64_t n) : channels(c), total(n) {
    const int64_t lcm = c / std::gcd(c, int64_t{16}) * 16;
    period = lcm * std::max<int64_t>(1, 1024 / lcm);
    piece = period * std::max<int64_t>(1, 65536 / period);
  }
  int64_t pieces() const { return (total + piece - 1) / piece; }

  template <typename T>
  std::vector<T> Tile(const std::vector<double>& per_channel) const {
    std::vector<T> tiled(period);
    for (int64_t j = 0; j < period; ++j) tiled[j] = static_cast<T>(per_channel[j % channels]);
    return tiled;
  }

  // body(piece, offset, count) for every run of at most one period; runs
  // start at multiples of the period.
  template <typename F>
  void ForEachRun(const F& body) const {
    at::parallel_for(0, pieces(), 1, [&](int64_t begin, int64_t end) {
      for (int64_t p = begin; p < end; ++p) {
        const int64_t stop = std::min(total, (p + 1) * piece);
        for (int64_t o = p * piece; o < stop; o += period) body(p, o, std::min(period, stop - o));
      }
    });
  }

  // Per-channel totals of `stats` sums that `add(piece_sums, offset, count)`
  // accumulates per position in the period (piece_sums: stats x period).
  template <typename F>
  std::vector<std::vector<double>> ChannelSums(int stats, const F& add) const {
    std::vector<double> partial(pieces() * stats * period, 0.0);
    ForEachRun([&](int64_t p, int64_t offset, int64_t count) { add(&partial[p * stats * period], offset, count); });
    std::vector<std::vector<double>> sums(stats, std::vector<double>(channels, 0.0));
    for (int s = 0; s < stats; ++s) {
      std::vector<double> by_position(period, 0.0);
      for (int64_t p = 0; p < pieces(); ++p) {
        const double* part = &partial[(p * stats + s) * period];
        for (int64_t j = 0; j < period; ++j) by_position[j] += part[j];
      }
      for (int64_t j = 0; j < period; ++j) sums[s][j % channels] += by_position[j];
    }
    return sums;
  }
};

// The loops over one run (at most a period) of the flat array; index j is
// also the index into the per-channel tiles. Separate restrict pointers and
// no branches, so that they vectorise. z = x * scale + shift, then the ReLU:
// the same float operations forward and backward, so the ReLU mask is
// recomputed exactly.
void AddMoments(const float* __restrict x, int64_t n, double* __restrict sum, double* __restrict sum_sq) {
  for (int64_t j = 0; j < n; ++j) {
    const double v = x[j];
    sum[j] += v;
    sum_sq[j] += v * v;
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

struct Tiles {
  const float* scale;
  const float* shift;
  const float* mean;
};

template <bool kRelu>
void AddGradientSums(const float* __restrict x, const float* __restrict dy, int64_t n, const Tiles& t,
                     double* __restrict sum_dz, double* __restrict sum_dz_x) {
  const float* __restrict scale = t.scale;
  const float* __restrict shift = t.shift;
  const float* __restrict mean = t.mean;
  for (int64_t j = 0; j < n; ++j) {
    const float dz = kRelu ? (x[j] * scale[j] + shift[j] > 0.0f ? dy[j] : 0.0f) : dy[j];
    sum_dz[j] += dz;
    sum_dz_x[j] += static_cast<double>(dz) * (static_cast<double>(x[j]) - static_cast<double>(mean[j]));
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
    const float dz = kRelu ? (x[j] * scale[j] + shift[j] > 0.0f ? dy[j] : 0.0f) : dy[j];
    dx[j] = k1[j] * dz + k2[j] * (x[j] - mean[j]) + k3[j];
  }
}

class BatchNormReLUFunction : public torch::autograd::Function<BatchNormReLUFunction> {
 public:
  // x channels-last contiguous float; running statistics updated in place
  // in training mode with `factor` (the momentum).
  static at::Tensor forward(AutogradContext* ctx, const at::Tensor& x, const at::Tensor& weight,
                            const at::Tensor& bias, const at::Tensor& running_mean, const at::Tensor& running_var,
                            bool training, double factor, double eps, bool relu) {
    const int64_t c = x.size(1);
    const FlatLayout layout(c, x.numel());
    const int64_t count = x.numel() / c;
    const float* xp = x.data_ptr<float>();
    std::vector<double> mean(c), var(c);
    if (training) {
      const auto sums = layout.ChannelSums(2, [&](double* acc, int64_t offset, int64_t n) {
        AddMoments(xp + offset, n, acc, acc + layout.period);
      });
      for (int64_t k = 0; k < c; ++k) {
        mean[k] = sums[0][k] / count;
        var[k] = std::max(0.0, sums[1][k] / count - mean[k] * mean[k]);
      }
      torch::NoGradGuard no_grad;
      const at::Tensor batch_mean = torch::tensor(mean, torch::kDouble).to(running_mean.dtype());
      const double unbias = count > 1 ? static_cast<double>(count) / (count - 1) : 1.0;
      const at::Tensor batch_var = torch::tensor(var, torch::kDouble).mul_(unbias).to(running_var.dtype());
      running_mean.mul_(1 - factor).add_(batch_mean, factor);
      running_var.mul_(1 - factor).add_(batch_var, factor);
    } else {
      const at::Tensor rm = running_mean.to(torch::kDouble).contiguous(), rv = running_var.to(torch::kDouble).contiguous();
      mean.assign(rm.data_ptr<double>(), rm.data_ptr<double>() + c);
      var.assign(rv.data_ptr<double>(), rv.data_ptr<double>() + c);
    }
    const at::Tensor gamma = weight.to(torch::kDouble).contiguous(), beta = bias.to(torch::kDouble).contiguous();
    // Per channel: mean, invstd, scale, shift (the last two as floats).
    at::Tensor constants = torch::empty({4, c}, torch::kDouble);
    double* k = constants.data_ptr<double>();
    for (int64_t i = 0; i < c; ++i) {
      const double invstd = 1.0 / std::sqrt(var[i] + eps);
      const double g = gamma.data_ptr<double>()[i], b = beta.data_ptr<double>()[i];
      k[i] = mean[i];
      k[c + i] = invstd;
      k[2 * c + i] = static_cast<float>(g * invstd);
      k[3 * c + i] = static_cast<float>(b - mean[i] * g * invstd);
    }
    const std::vector<float> scale = layout.Tile<float>(std::vector<double>(k + 2 * c, k + 3 * c));
    const std::vector<float> shift = layout.Tile<float>(std::vector<double>(k + 3 * c, k + 4 * c));
    at::Tensor y = at::empty_like(x);
    float* yp = y.data_ptr<float>();
    layout.ForEachRun([&](int64_t, int64_t offset, int64_t n) {
      if (relu) {
        Normalize<true>(xp + offset, n, scale.data(), shift.data(), yp + offset);
      } else {
        Normalize<false>(xp + offset, n, scale.data(), shift.data(), yp + offset);
      }
    });
    ctx->save_for_backward({x, weight});
    ctx->saved_data["constants"] = constants;
    ctx->saved_data["training"] = training;
    ctx->saved_data["relu"] = relu;
    return y;
  }

  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const variable_list saved = ctx->get_saved_variables();
    const at::Tensor& x = saved[0];
    const bool training = ctx->saved_data["training"].toBool(), relu = ctx->saved_data["relu"].toBool();
    const at::Tensor constants = ctx->saved_data["constants"].toTensor();
    const at::Tensor gamma = saved[1].to(torch::kDouble).contiguous();
    const at::Tensor dy = grads[0].contiguous(at::MemoryFormat::ChannelsLast);
    const int64_t c = x.size(1), count = x.numel() / c;
    const FlatLayout layout(c, x.numel());
    const double* k = constants.data_ptr<double>();
    auto row = [&](int r) { return std::vector<double>(k + r * c, k + (r + 1) * c); };
    const std::vector<double> mean = row(0), invstd = row(1);
    const std::vector<float> scale = layout.Tile<float>(row(2)), shift = layout.Tile<float>(row(3));
    const std::vector<float> mean_f = layout.Tile<float>(mean);
    const float* xp = x.data_ptr<float>();
    const float* dyp = dy.data_ptr<float>();
    const Tiles tiles{scale.data(), shift.data(), mean_f.data()};
    // Sums of dz (dy through the ReLU) and dz * (x - mean) per channel.
    const auto sums = layout.ChannelSums(2, [&](double* acc, int64_t offset, int64_t n) {
      if (relu) {
        AddGradientSums<true>(xp + offset, dyp + offset, n, tiles, acc, acc + layout.period);
      } else {
        AddGradientSums<false>(xp + offset, dyp + offset, n, tiles, acc, acc + layout.period);
      }
    });
    // dx = k1 dz + k2 (x - mean) + k3 (training: the batch statistics'
    // dependence on x; eval: k2 = k3 = 0).
    std::vector<double> k1(c), k2(c, 0.0), k3(c, 0.0);
    at::Tensor grad_gamma = torch::empty({c}, torch::kDouble), grad_beta = torch::empty({c}, torch::kDouble);
    for (int64_t i = 0; i < c; ++i) {
      const double g = gamma.data_ptr<double>()[i];
      // The sums are about the float mean; correct them to the exact one.
      const double dzx = sums[1][i] - sums[0][i] * (mean[i] - static_cast<float>(mean[i]));
      k1[i] = g * invstd[i];
      if (training) {
        k2[i] = -g * invstd[i] * invstd[i] * invstd[i] * dzx / count;
        k3[i] = -g * invstd[i] * sums[0][i] / count;
      }
      grad_gamma.data_ptr<double>()[i] = dzx * invstd[i];
      grad_beta.data_ptr<double>()[i] = sums[0][i];
    }
    at::Tensor dx;
    if (ctx->needs_input_grad(0)) {
      dx = at::empty_like(x);
      float* dxp = dx.data_ptr<float>();
      const std::vector<float> t1 = layout.Tile<float>(k1), t2 = layout.Tile<float>(k2), t3 = layout.Tile<float>(k3);
      const float* k_tiles[3] = {t1.data(), t2.data(), t3.data()};
      layout.ForEachRun([&](int64_t, int64_t offset, int64_t n) {
        if (relu) {
          InputGradient<true>(xp + offset, dyp + offset, n, tiles, k_tiles, dxp + offset);
        } else {
          InputGradient<false>(xp + offset, dyp + offset, n, tiles, k_tiles, dxp + offset);
        }
      });
    }
    const auto type = saved[1].dtype();
    return {dx,          grad_gamma.to(type), grad_beta.to(type), at::Tensor(), at::Tensor(), at::Tensor(),
            at::Tensor(), at::Tensor(),        at::Tensor()};
  }
};

}  // namespace

void SetFastLayers(bool enabled) { Mask().store(enabled ? kAllLayers : 0); }
void SetFastLayer(FastLayer layer, bool enabled) {
  const int bit = 1 << static_cast<int>(layer);
  if (enabled) {
    Mask().fetch_or(bit);
  } else {
    Mask().fetch_and(~bit);
  }
}
bool FastLayerEnabled(FastLayer layer) { return (Mask().load() >> static_cast<int>(layer)) & 1; }
bool FastLayersEnabled() { return Mask().load() == kAllLayers; }

at::Tensor ConvTranspose2dViaConv(const at::Tensor& input, const at::Tensor& weight, const at::Tensor& bias,
                                  at::IntArrayRef stride, at::IntArrayRef padding, at::IntArrayRef output_padding) {
  TORCH_CHECK(input.dim() == 4 && weight.dim() == 4, "ConvTranspose2dViaConv: 4-d input and weight, got ",
              input.sizes(), " and ", weight.sizes());
  TORCH_CHECK(stride.size() == 2 && padding.size() == 2 && output_padding.size() == 2,
              "ConvTranspose2dViaConv: stride, padding, output_padding must have 2 entries");
  return ConvTranspose2dFunction::apply(input, weight, bias, ToVector(stride), ToVector(padding),
                                        ToVector(output_padding));
}

at::Tensor BatchNorm2dReLU(torch::nn::BatchNorm2dImpl& bn, const at::Tensor& x, bool relu) {
  const auto& o = bn.options;
  const bool covered = FastLayerEnabled(FastLayer::kBatchNorm) && o.affine() && o.track_running_stats() && x.dim() == 4 &&
                       x.is_cpu() && x.scalar_type() == at::kFloat && x.size(1) == o.num_features() &&
                       x.is_contiguous(at::MemoryFormat::ChannelsLast) && x.numel() > 0;
  if (!covered) {
    const at::Tensor y = bn.forward(x);
    return relu ? torch::relu(y) : y;
  }
  // As BatchNormImplBase::forward.
  const bool training = bn.is_training();
  double factor = o.momentum().value_or(0.0);
  if (training && bn.num_batches_tracked.defined()) {
    torch::NoGradGuard no_grad;
    bn.num_batches_tracked += 1;
    if (!o.momentum().has_value()) factor = 1.0 / bn.num_batches_tracked.item<double>();
  }
  return BatchNormReLUFunction::apply(x, bn.weight, bn.bias, bn.running_mean, bn.running_var, training, factor,
                                      o.eps(), relu);
}

at::Tensor ToChannelsLast(const at::Tensor& x) {
  return x.to(x.options(), /*non_blocking=*/false, /*copy=*/false, at::MemoryFormat::ChannelsLast);
}

at::Tensor FastConvTranspose2dImpl::forward(const at::Tensor& input,
                                            const c10::optional<at::IntArrayRef>& output_size) {
  const auto& o = options;
  const auto* padding = c10::get_if<torch::ExpandingArray<2>>(&o.padding());
  const bool plain = padding != nullptr && o.groups() == 1 && (*o.dilation())[0] == 1 && (*o.dilation())[1] == 1 &&
                     c10::get_if<torch::enumtype::kZeros>(&o.padding_mode()) != nullptr && input.dim() == 4;
  if (!FastLayerEnabled(FastLayer::kConvTranspose) || output_size.has_value() || !plain || !input.is_cpu() ||
      input.scalar_type() != at::kFloat) {
    return torch::nn::ConvTranspose2dImpl::forward(input, output_size);
  }
  return ConvTranspose2dViaConv(input, weight, bias, o.stride(), *padding, o.output_padding());
}

}  // namespace carnet::models
