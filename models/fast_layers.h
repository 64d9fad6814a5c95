// Faster CPU forms of the autoencoder's layers that compute the same function
// as the torch modules they stand in for (same parameters, same names, the
// results equal up to float rounding; bitwise deterministic for a given
// thread count):
//  - ConvTranspose2d runs as the input-gradient of the Conv2d it transposes
//    (and its backward as that Conv2d and its weight-gradient), so oneDNN
//    does the work: LibTorch 1.13 sends transposed convolutions to a slow
//    im2col + reference-BLAS path.
//  - The conv stacks run in channels-last layout, where oneDNN is faster on
//    these thin maps.
//  - BatchNorm2d (+ the ReLU after it) is one pass for the statistics and one
//    for the output, forward and backward, over the channels-last data seen
//    as a flat array: LibTorch's kernels are slow on 1 to 8 channels. Sums
//    are taken in double over blocks that do not depend on the thread count,
//    so results are bitwise the same for any thread count.
// Each is switched in code, or for any binary with CARNET_FAST_LAYERS, a
// comma-separated subset of channels_last,conv_transpose,batch_norm. Unset,
// all are off in the library; //train:run sets them from the run spec's
// "fast_layers" (default on). fast_layers_golden_test holds them to the
// golden fixtures (eval mode within tolerance; train mode as close to the
// float64 value as the reference itself).
// //benchmarks:train_step times any set.
#ifndef CARNET_MODELS_FAST_LAYERS_H_
#define CARNET_MODELS_FAST_LAYERS_H_

#include <ATen/core/Tensor.h>
#include <torch/nn/modules/batchnorm.h>
#include <torch/nn/modules/conv.h>
#include <torch/nn/pimpl.h>

namespace carnet::models {

enum class FastLayer { kChannelsLast, kConvTranspose, kBatchNorm };

// Process-wide; the default comes from CARNET_FAST_LAYERS (see above). Off
// gives LibTorch's own layer paths, except that the conv stacks then run
// layer by layer (same kernels, same results).
void SetFastLayers(bool enabled);  // all of them
void SetFastLayer(FastLayer layer, bool enabled);
bool FastLayerEnabled(FastLayer layer);
bool FastLayersEnabled();  // all of them
// A benchmark's --fast_layers: false = none; true = all on (as //train:run),
// unless CARNET_FAST_LAYERS names a subset, which then stays.
void ApplyFastLayersFlag(bool on);

// torch::nn::ConvTranspose2d (same options, parameters and initialisation)
// whose forward takes the fast path while kConvTranspose is on (and no
// output_size is asked for). The signature is the base's: its default
// argument is declared there for AnyModule.
class FastConvTranspose2dImpl : public torch::nn::ConvTranspose2dImpl {
 public:
  using torch::nn::ConvTranspose2dImpl::ConvTranspose2dImpl;
  at::Tensor forward(const at::Tensor& input, const c10::optional<at::IntArrayRef>& output_size = c10::nullopt);
};
TORCH_MODULE(FastConvTranspose2d);

// conv_transpose2d(input, weight, bias, stride, padding, output_padding)
// (dilation 1, groups 1) through oneDNN's convolution kernels. `bias` may be
// undefined.
at::Tensor ConvTranspose2dViaConv(const at::Tensor& input, const at::Tensor& weight, const at::Tensor& bias,
                                  at::IntArrayRef stride, at::IntArrayRef padding, at::IntArrayRef output_padding);

// bn(x), then ReLU if `relu`, as BatchNorm2dImpl::forward does it (train
// mode: batch statistics, running statistics and num_batches_tracked
// updated; eval mode: running statistics). Falls back to torch's modules for
// what the fast kernel does not cover (non-float, not affine, no running
// statistics).
at::Tensor BatchNorm2dReLU(torch::nn::BatchNorm2dImpl& bn, const at::Tensor& x, bool relu);

// `x` (N, C, H, W) with channels-last strides (a differentiable copy unless
// it already has them).
at::Tensor ToChannelsLast(const at::Tensor& x);

}  // namespace carnet::models

#endif  // CARNET_MODELS_FAST_LAYERS_H_
