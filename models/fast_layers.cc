#include "models/fast_layers.h"

#include <ATen/Parallel.h>
#include <torch/csrc/autograd/custom_function.h>
#include <torch/nn.h>
#include <torch/utils.h>
#include <torch/autograd.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <string>
#include <cmath>
#include <numeric>
#include <vector>

#include "models/batch_norm_kernel.h"

namespace carnet::models {
namespace {

using torch::autograd::AutogradContext;
using torch::autograd::variable_list;

constexpr const char* kLayerNames[] = {"channels_last", "conv_transpose", "batch_norm"};
constexpr int kAllLayers = (1 << 3) - 1;
// The library's default is off, so that models compute with LibTorch's own
// kernels (the golden tests compare those at 1e-5); //train:run turns them
// all on (a run spec's "fast_layers", default true) and so does
// //benchmarks:train_step. Through the 13 train-mode batch norms of the
// golden fixtures (2 images) any change of float summation order grows
// ~1000x, so the fast path differs from the fixtures' train-mode latents by
// up to 1.3e-4, but the fixtures themselves lie 3e-5 to 1e-4 from the
// float64 value of the same function and the fast path is as close to it
// (fast_layers_golden_test); in eval mode it is within 1e-5.
constexpr int kDefaultLayers = 0;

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


// ---- Batch norm (+ ReLU) over the data as a flat array ----
// The work is cut into runs of contiguous elements and the runs into
// pieces; neither depends on the thread count, and sums are reduced piece
// by piece in order. Every position q of a run maps to one channel, so
// per-channel constants tiled over the positions line up with every run and
// the inner loops vectorise:
//  - channels-last: element i is channel i % C; runs are periods (a multiple
//    of C and of 16), position q is channel q % C;
//  - contiguous (NCHW): runs are pieces of one (n, c) plane, at most R long;
//    a run of channel c uses positions c*R .. c*R+R-1.
struct FlatLayout {
  bool channels_last;
  int64_t channels, total, plane, run, positions, piece;
  FlatLayout(bool cl, int64_t c, int64_t n, int64_t plane_size)
      : channels_last(cl), channels(c), total(n), plane(plane_size) {
    if (channels_last) {
      const int64_t lcm = c / std::gcd(c, int64_t{16}) * 16;
      run = lcm * std::max<int64_t>(1, 1024 / lcm);
      positions = run;
      piece = run * std::max<int64_t>(1, 65536 / run);
    } else {
      run = std::min<int64_t>(plane, 1024);
      positions = c * run;
      piece = plane * std::max<int64_t>(1, 65536 / plane);  // whole planes
    }
  }
  int64_t pieces() const { return (total + piece - 1) / piece; }
  int64_t ChannelOf(int64_t q) const { return channels_last ? q % channels : q / run; }

  // Per-channel values at every position a run reads: all of them for
  // contiguous data, the first min(positions, total) for channels-last (a
  // tensor smaller than one period reads no further). Filled without a
  // division per position: at batch 1 the tiling cost more than the loops.
  template <typename T, typename V>
  std::vector<T> Tile(const std::vector<V>& per_channel) const {
    std::vector<T> tiled(channels_last ? std::min(positions, total) : positions);
    const int64_t n = static_cast<int64_t>(tiled.size());
    if (channels_last) {
      for (int64_t q = 0; q < n;) {
        for (int64_t k = 0; k < channels && q < n; ++k, ++q) tiled[q] = static_cast<T>(per_channel[k]);
      }
    } else {
      for (int64_t k = 0; k < channels; ++k) {
        std::fill_n(tiled.begin() + k * run, run, static_cast<T>(per_channel[k]));
      }
    }
    return tiled;
  }

  // body(piece, offset, count, first_position) for every run.
  template <typename F>
  void ForEachRun(const F& body) const {
    at::parallel_for(0, pieces(), 1, [&](int64_t begin, int64_t end) {
      for (int64_t p = begin; p < end; ++p) {
        const int64_t stop = std::min(total, (p + 1) * piece);
        if (channels_last) {
          for (int64_t o = p * piece; o < stop; o += run) body(p, o, std::min(run, stop - o), int64_t{0});
        } else {
          for (int64_t start = p * piece; start < stop; start += plane) {
            const int64_t first = (start / plane) % channels * run;
            for (int64_t o = start; o < start + plane; o += run) body(p, o, std::min(run, start + plane - o), first);
          }
        }
      }
    });
  }

  // Per-channel totals of `stats` sums that add(piece_sums, offset, count,
  // first_position) accumulates per position (piece_sums: stats x positions).
  template <typename F>
  std::vector<std::vector<double>> ChannelSums(int stats, const F& add) const {
    std::vector<double> partial(pieces() * stats * positions, 0.0);
    ForEachRun([&](int64_t p, int64_t offset, int64_t count, int64_t first) {
      add(&partial[p * stats * positions], offset, count, first);
    });
    std::vector<std::vector<double>> sums(stats, std::vector<double>(channels, 0.0));
    for (int s = 0; s < stats; ++s) {
      std::vector<double> by_position(positions, 0.0);
      for (int64_t p = 0; p < pieces(); ++p) {
        const double* part = &partial[(p * stats + s) * positions];
        for (int64_t q = 0; q < positions; ++q) by_position[q] += part[q];
      }
      for (int64_t q = 0; q < positions; ++q) sums[s][ChannelOf(q)] += by_position[q];
    }
    return sums;
  }
};

using bn_kernel::Tiles;

// The loops of the batch norm (models/batch_norm_kernel.h), for this CPU.
const bn_kernel::Loops& Loops() {
  static const bn_kernel::Loops& loops = bn_kernel::LoopsFor(BestKernelVariant());
  return loops;
}

// x is channels-last or contiguous (BatchNorm2dReLU checks).
FlatLayout LayoutOf(const at::Tensor& x) {
  const bool cl = !x.is_contiguous() && x.is_contiguous(at::MemoryFormat::ChannelsLast);
  return FlatLayout(cl, x.size(1), x.numel(), x.size(2) * x.size(3));
}

// The per-channel affine map LibTorch's kernel applies, in float: alpha =
// invstd * weight, beta = bias - mean * alpha.
struct Affine {
  std::vector<float> alpha, beta;
  Affine(const std::vector<float>& mean_f, const std::vector<float>& invstd_f, const at::Tensor& weight,
         const at::Tensor& bias)
      : alpha(mean_f.size()), beta(mean_f.size()) {
    const at::Tensor w = weight.contiguous(), b = bias.contiguous();
    for (size_t i = 0; i < alpha.size(); ++i) {
      alpha[i] = invstd_f[i] * w.data_ptr<float>()[i];
      beta[i] = b.data_ptr<float>()[i] - mean_f[i] * alpha[i];
    }
  }
};

// y = relu?(x * alpha + beta): the forward of both modes and the whole of
// an inference call.
at::Tensor Normalize(const at::Tensor& x, const FlatLayout& layout, const Affine& affine, bool relu) {
  const bn_kernel::Loops& loops = Loops();
  const std::vector<float> scale = layout.Tile<float>(affine.alpha), shift = layout.Tile<float>(affine.beta);
  at::Tensor y = at::empty_like(x);
  const float* xp = x.data_ptr<float>();
  float* yp = y.data_ptr<float>();
  layout.ForEachRun([&](int64_t, int64_t offset, int64_t n, int64_t first) {
    loops.normalize(relu, xp + offset, n, scale.data() + first, shift.data() + first, yp + offset);
  });
  return y;
}

// Eval-mode mean and invstd per channel from the running statistics, as
// LibTorch's kernel computes them in float.
void EvalStatistics(const at::Tensor& running_mean, const at::Tensor& running_var, double eps,
                    std::vector<float>& mean_f, std::vector<float>& invstd_f) {
  const at::Tensor rm = running_mean.to(torch::kFloat).contiguous();
  const at::Tensor rv = running_var.to(torch::kFloat).contiguous();
  for (size_t k = 0; k < mean_f.size(); ++k) {
    mean_f[k] = rm.data_ptr<float>()[k];
    invstd_f[k] = 1.0f / std::sqrt(rv.data_ptr<float>()[k] + static_cast<float>(eps));
  }
}

class BatchNormReLUFunction : public torch::autograd::Function<BatchNormReLUFunction> {
 public:
  // x channels-last contiguous float; running statistics updated in place
  // in training mode with `factor` (the momentum).
  static at::Tensor forward(AutogradContext* ctx, const at::Tensor& x, const at::Tensor& weight,
                            const at::Tensor& bias, const at::Tensor& running_mean, const at::Tensor& running_var,
                            bool training, double factor, double eps, bool relu) {
    const bn_kernel::Loops& loops = Loops();
    const int64_t c = x.size(1);
    const FlatLayout layout = LayoutOf(x);
    const int64_t count = x.numel() / c;
    const float* xp = x.data_ptr<float>();
    // mean and invstd per channel, in double, and as floats the way
    // LibTorch's kernel rounds them (its output is x * alpha + beta with
    // alpha = invstd * weight, beta = bias - mean * alpha, in float).
    std::vector<double> mean(c), invstd(c);
    std::vector<float> mean_f(c), invstd_f(c);
    if (training) {
      // LibTorch's two passes: the mean (summed in double, rounded to
      // float), then the float squares of x - mean summed in double.
      const auto sums = layout.ChannelSums(1, [&](double* acc, int64_t offset, int64_t n, int64_t first) {
        loops.add_values(xp + offset, n, acc + first);
      });
      for (int64_t k = 0; k < c; ++k) {
        mean[k] = sums[0][k] / count;
        mean_f[k] = static_cast<float>(mean[k]);
      }
      const std::vector<float> mean_tiles = layout.Tile<float>(mean_f);
      const auto squares = layout.ChannelSums(1, [&](double* acc, int64_t offset, int64_t n, int64_t first) {
        loops.add_squared_deviations(xp + offset, n, mean_tiles.data() + first, acc + first);
      });
      std::vector<double> var(c);
      for (int64_t k = 0; k < c; ++k) {
        const float var_sum = static_cast<float>(squares[0][k]);
        const float biased = var_sum / static_cast<float>(count);
        invstd[k] = 1.0 / std::sqrt(static_cast<double>(biased) + eps);
        invstd_f[k] = static_cast<float>(invstd[k]);
        mean[k] = mean_f[k];  // backward works from the statistics used
        var[k] = count > 1 ? var_sum / static_cast<float>(count - 1) : biased;
      }
      torch::NoGradGuard no_grad;
      const at::Tensor batch_mean = torch::tensor(mean, torch::kDouble).to(running_mean.dtype());
      const at::Tensor batch_var = torch::tensor(var, torch::kDouble).to(running_var.dtype());
      running_mean.mul_(1 - factor).add_(batch_mean, factor);
      running_var.mul_(1 - factor).add_(batch_var, factor);
    } else {
      EvalStatistics(running_mean, running_var, eps, mean_f, invstd_f);
      for (int64_t k = 0; k < c; ++k) {
        mean[k] = mean_f[k];
        invstd[k] = invstd_f[k];
      }
    }
    // Per channel: mean, invstd, alpha, beta.
    at::Tensor constants = torch::empty({4, c}, torch::kDouble);
    double* k = constants.data_ptr<double>();
    const Affine affine(mean_f, invstd_f, weight, bias);
    for (int64_t i = 0; i < c; ++i) {
      k[i] = mean[i];
      k[c + i] = invstd[i];
      k[2 * c + i] = affine.alpha[i];
      k[3 * c + i] = affine.beta[i];
    }
    at::Tensor y = Normalize(x, layout, affine, relu);
    ctx->save_for_backward({x, weight});
    ctx->saved_data["constants"] = constants;
    ctx->saved_data["training"] = training;
    ctx->saved_data["relu"] = relu;
    return y;
  }

  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const bn_kernel::Loops& loops = Loops();
    const variable_list saved = ctx->get_saved_variables();
    const at::Tensor& x = saved[0];
    const bool training = ctx->saved_data["training"].toBool(), relu = ctx->saved_data["relu"].toBool();
    const at::Tensor constants = ctx->saved_data["constants"].toTensor();
    const at::Tensor gamma = saved[1].to(torch::kDouble).contiguous();
    const FlatLayout layout = LayoutOf(x);
    const at::Tensor dy =
        grads[0].contiguous(layout.channels_last ? at::MemoryFormat::ChannelsLast : at::MemoryFormat::Contiguous);
    const int64_t c = x.size(1), count = x.numel() / c;
    const double* k = constants.data_ptr<double>();
    auto row = [&](int r) { return std::vector<double>(k + r * c, k + (r + 1) * c); };
    const std::vector<double> mean = row(0), invstd = row(1);
    const std::vector<float> scale = layout.Tile<float>(row(2)), shift = layout.Tile<float>(row(3));
    const std::vector<float> mean_f = layout.Tile<float>(mean);
    const float* xp = x.data_ptr<float>();
    const float* dyp = dy.data_ptr<float>();
    const Tiles tiles{scale.data(), shift.data(), mean_f.data()};
    // Sums of dz (dy through the ReLU) and dz * (x - mean) per channel.
    const auto sums = layout.ChannelSums(2, [&](double* acc, int64_t offset, int64_t n, int64_t first) {
      const Tiles run_tiles{tiles.scale + first, tiles.shift + first, tiles.mean + first};
      double* s1 = acc + first;
      double* s2 = acc + layout.positions + first;
      loops.add_gradient_sums(relu, xp + offset, dyp + offset, n, run_tiles, s1, s2);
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
      layout.ForEachRun([&](int64_t, int64_t offset, int64_t n, int64_t first) {
        const Tiles run_tiles{tiles.scale + first, tiles.shift + first, tiles.mean + first};
        const float* k_tiles[3] = {t1.data() + first, t2.data() + first, t3.data() + first};
        loops.input_gradient(relu, xp + offset, dyp + offset, n, run_tiles, k_tiles, dxp + offset);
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
void ApplyFastLayersFlag(bool on) {
  if (!on) {
    SetFastLayers(false);
  } else if (std::getenv("CARNET_FAST_LAYERS") == nullptr) {
    SetFastLayers(true);
  }
}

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
                       (x.is_contiguous() || x.is_contiguous(at::MemoryFormat::ChannelsLast)) && x.numel() > 0;
  if (!covered) {
    const at::Tensor y = bn.forward(x);
    return relu ? torch::relu(y) : y;
  }
  // As BatchNormImplBase::forward.
  const bool training = bn.is_training();
  if (!training && !at::GradMode::is_enabled()) {
    // Inference (a frozen backbone, evaluation): the same loops without the
    // autograd node, whose bookkeeping cost as much as the loops at batch 1.
    std::vector<float> mean_f(x.size(1)), invstd_f(x.size(1));
    EvalStatistics(bn.running_mean, bn.running_var, o.eps(), mean_f, invstd_f);
    return Normalize(x, LayoutOf(x), Affine(mean_f, invstd_f, bn.weight, bn.bias), relu);
  }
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
