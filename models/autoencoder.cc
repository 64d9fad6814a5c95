#include "models/autoencoder.h"

#include <torch/nn.h>

#include "models/attention.h"
#include "models/fast_layers.h"

namespace carnet::models {
namespace {

torch::nn::Sequential MakeSequential(const std::vector<LayerSpec>& layers) {
  torch::nn::Sequential seq;
  for (const LayerSpec& layer : layers) seq->push_back(MakeLayer(layer));
  return seq;
}

// seq(x), with each BatchNorm2d (and a ReLU right after it) run by
// BatchNorm2dReLU (which falls back to the modules where it must).
at::Tensor RunFast(torch::nn::Sequential& seq, at::Tensor x) {
  const size_t n = seq->size();
  for (size_t i = 0; i < n; ++i) {
    auto* bn = seq->ptr(i)->as<torch::nn::BatchNorm2dImpl>();
    if (bn == nullptr) {
      x = (seq->begin() + i)->forward(x);
      continue;
    }
    const bool relu = i + 1 < n && seq->ptr(i + 1)->as<torch::nn::ReLUImpl>() != nullptr;
    x = BatchNorm2dReLU(*bn, x, relu);
    if (relu) ++i;
  }
  return x;
}

}  // namespace

torch::nn::AnyModule MakeLayer(const LayerSpec& l) {
  switch (l.kind) {
    case LayerKind::kConv:
      return torch::nn::AnyModule(torch::nn::Conv2d(
          torch::nn::Conv2dOptions(l.in, l.out, l.kernel).stride(l.stride).padding(l.padding)));
    case LayerKind::kConvTranspose:
      return torch::nn::AnyModule(FastConvTranspose2d(torch::nn::ConvTranspose2dOptions(l.in, l.out, l.kernel)
                                                          .stride(l.stride)
                                                          .padding(l.padding)
                                                          .output_padding(l.output_padding)));
    case LayerKind::kAttention:
      return torch::nn::AnyModule(LocalSelfAttention2d(l.in, l.out, l.kernel, l.padding));
    case LayerKind::kBatchNorm:
      return torch::nn::AnyModule(
          torch::nn::BatchNorm2d(torch::nn::BatchNorm2dOptions(l.out).momentum(0.1).eps(1e-5)));
    case LayerKind::kReLU:
      return torch::nn::AnyModule(torch::nn::ReLU());
  }
  TORCH_CHECK(false, "MakeLayer: unknown layer kind");
}

AutoencoderImpl::AutoencoderImpl(Architecture arch) : arch_(std::move(arch)) {
  if (!arch_.pre.empty()) pre_ = register_module("pre", MakeSequential(arch_.pre));
  encoder_ = register_module("encoder", MakeSequential(arch_.encoder));
  decoder_ = register_module("decoder", MakeSequential(arch_.decoder));
}

// The conv stacks run channels-last when the fast layers are on (every layer
// keeps its input's layout); the attention stem stays in torch's default
// layout, which its views need. Results are returned in the default layout.
at::Tensor AutoencoderImpl::Encode(const at::Tensor& images) {
  at::Tensor x = pre_ ? pre_->forward(images) : images;
  if (FastLayerEnabled(FastLayer::kChannelsLast)) x = ToChannelsLast(x);
  return RunFast(encoder_, x).flatten(1).contiguous();
}

at::Tensor AutoencoderImpl::Decode(const at::Tensor& latents) {
  at::Tensor x = latents.view({latents.size(0), latents.size(1), 1, 1});
  if (FastLayerEnabled(FastLayer::kChannelsLast)) x = ToChannelsLast(x);
  return RunFast(decoder_, x).contiguous();
}

at::Tensor AutoencoderImpl::forward(const at::Tensor& images) { return Decode(Encode(images)); }

}  // namespace carnet::models
