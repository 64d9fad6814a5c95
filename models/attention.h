// The stand-alone local self-attention layer of SPEC 1.2 (Ramachandran et
// al.'s "AttentionConv", as used by the reference code): per output channel,
// q * k over a k x k zero-padded window with relative position offsets added
// to the keys (rel_h on the first half of the channels, rel_w on the second),
// softmax over the window, weighted sum of v. No sum over channels.
#ifndef CARNET_MODELS_ATTENTION_H_
#define CARNET_MODELS_ATTENTION_H_

#include <torch/nn/module.h>
#include <torch/nn/modules/conv.h>
#include <torch/nn/pimpl.h>

namespace carnet::models {

class LocalSelfAttention2dImpl : public torch::nn::Module {
 public:
  // stride must be 1 and padding (kernel - 1) / 2 (the output keeps H x W);
  // out_channels must be even. Checked by the architecture parser.
  LocalSelfAttention2dImpl(int64_t in_channels, int64_t out_channels, int64_t kernel_size, int64_t padding);

  // (N, in, H, W) -> (N, out, H, W).
  at::Tensor forward(const at::Tensor& x);

  // q, k, v: Kaiming-normal (fan_out, ReLU); rel_h, rel_w: N(0, 1).
  void reset_parameters();

 private:
  int64_t out_channels_, kernel_size_, padding_;
  // Names as in the reference state dict: query_conv, key_conv, value_conv,
  // rel_h (out/2,1,1,k,1), rel_w (out/2,1,1,1,k).
  torch::nn::Conv2d query_conv_{nullptr}, key_conv_{nullptr}, value_conv_{nullptr};
  at::Tensor rel_h_, rel_w_;
};
TORCH_MODULE(LocalSelfAttention2d);

}  // namespace carnet::models

#endif  // CARNET_MODELS_ATTENTION_H_
