#include "models/attention.h"

#include <torch/torch.h>

namespace carnet::models {

LocalSelfAttention2dImpl::LocalSelfAttention2dImpl(int64_t in_channels, int64_t out_channels,
                                                   int64_t kernel_size, int64_t padding)
    : out_channels_(out_channels), kernel_size_(kernel_size), padding_(padding) {
  TORCH_CHECK(out_channels % 2 == 0, "LocalSelfAttention2d: out_channels must be even, got ", out_channels);
  auto conv1x1 = [&] { return torch::nn::Conv2dOptions(in_channels, out_channels, 1).bias(false); };
  // Registration order as in the reference (rel_h, rel_w, key, query, value).
  rel_h_ = register_parameter("rel_h", torch::empty({out_channels / 2, 1, 1, kernel_size, 1}));
  rel_w_ = register_parameter("rel_w", torch::empty({out_channels / 2, 1, 1, 1, kernel_size}));
  key_conv_ = register_module("key_conv", torch::nn::Conv2d(conv1x1()));
  query_conv_ = register_module("query_conv", torch::nn::Conv2d(conv1x1()));
  value_conv_ = register_module("value_conv", torch::nn::Conv2d(conv1x1()));
  reset_parameters();
}

void LocalSelfAttention2dImpl::reset_parameters() {
  torch::NoGradGuard no_grad;
  for (auto* conv : {&key_conv_, &value_conv_, &query_conv_}) {
    torch::nn::init::kaiming_normal_((*conv)->weight, 0.0, torch::kFanOut, torch::kReLU);
  }
  torch::nn::init::normal_(rel_h_, 0.0, 1.0);
  torch::nn::init::normal_(rel_w_, 0.0, 1.0);
}

at::Tensor LocalSelfAttention2dImpl::forward(const at::Tensor& x) {
  const int64_t batch = x.size(0), height = x.size(2), width = x.size(3);
  const int64_t k = kernel_size_;
  const at::Tensor padded = torch::constant_pad_nd(x, {padding_, padding_, padding_, padding_});
  const at::Tensor q = query_conv_(x);
  // (N, C, H, W, k, k) windows of the padded keys and values.
  at::Tensor keys = key_conv_(padded).unfold(2, k, 1).unfold(3, k, 1);
  at::Tensor values = value_conv_(padded).unfold(2, k, 1).unfold(3, k, 1);
  std::vector<at::Tensor> halves = keys.split(out_channels_ / 2, 1);
  keys = torch::cat({halves[0] + rel_h_, halves[1] + rel_w_}, 1);
  keys = keys.contiguous().view({batch, 1, out_channels_, height, width, -1});
  values = values.contiguous().view({batch, 1, out_channels_, height, width, -1});
  const at::Tensor logits = q.view({batch, 1, out_channels_, height, width, 1}) * keys;
  const at::Tensor weights = torch::softmax(logits, -1);
  return torch::einsum("bnchwk,bnchwk -> bnchw", {weights, values}).view({batch, -1, height, width});
}

}  // namespace carnet::models
