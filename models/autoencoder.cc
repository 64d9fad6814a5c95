#include "models/autoencoder.h"

#include <torch/torch.h>

#include "models/attention.h"

namespace carnet::models {
namespace {

torch::nn::Sequential MakeSequential(const std::vector<LayerSpec>& layers) {
  torch::nn::Sequential seq;
  for (const LayerSpec& layer : layers) seq->push_back(MakeLayer(layer));
  return seq;
}

}  // namespace

torch::nn::AnyModule MakeLayer(const LayerSpec& l) {
  switch (l.kind) {
    case LayerKind::kConv:
      return torch::nn::AnyModule(torch::nn::Conv2d(
          torch::nn::Conv2dOptions(l.in, l.out, l.kernel).stride(l.stride).padding(l.padding)));
    case LayerKind::kConvTranspose:
      return torch::nn::AnyModule(torch::nn::ConvTranspose2d(torch::nn::ConvTranspose2dOptions(l.in, l.out, l.kernel)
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

at::Tensor AutoencoderImpl::Encode(const at::Tensor& images) {
  at::Tensor x = pre_ ? pre_->forward(images) : images;
  return encoder_->forward(x).flatten(1);
}

at::Tensor AutoencoderImpl::Decode(const at::Tensor& latents) {
  return decoder_->forward(latents.view({latents.size(0), latents.size(1), 1, 1}));
}

at::Tensor AutoencoderImpl::forward(const at::Tensor& images) { return Decode(Encode(images)); }

}  // namespace carnet::models
