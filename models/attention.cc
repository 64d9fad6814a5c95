#include "models/attention.h"

#include <torch/nn.h>
#include <torch/utils.h>

#include <vector>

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
  // The 1x1 projections as one matrix product over channels (oneDNN's
  // convolution is very slow with 1 or 2 channels), on the zero-padded map:
  // a 1x1 convolution without bias keeps the padding zero, so the queries
  // are its centre crop.
  const at::Tensor padded = torch::constant_pad_nd(x.contiguous(), {padding_, padding_, padding_, padding_});
  const int64_t padded_h = padded.size(2), padded_w = padded.size(3);
  const at::Tensor weights =
      torch::cat({query_conv_->weight, key_conv_->weight, value_conv_->weight}, 0).flatten(1);  // (3C, in)
  const at::Tensor qkv =
      at::matmul(weights, padded.flatten(2)).view({batch, 3 * out_channels_, padded_h, padded_w});
  std::vector<at::Tensor> parts = qkv.split(out_channels_, 1);
  const at::Tensor q = parts[0].narrow(2, padding_, height).narrow(3, padding_, width);
  // Per window offset (dy, dx): logits q * (k shifted + rel), rel_h varying
  // with dy on the first half of the channels, rel_w with dx on the second.
  // The softmax over the k x k offsets is written out over the k*k maps
  // (shifted by their detached maximum, which leaves it unchanged).
  std::vector<at::Tensor> logits, values;
  for (int64_t dy = 0; dy < k; ++dy) {
    for (int64_t dx = 0; dx < k; ++dx) {
      const at::Tensor rel = torch::cat({rel_h_.select(3, dy).flatten(), rel_w_.select(4, dx).flatten()})
                                 .view({1, out_channels_, 1, 1});
      const at::Tensor key = parts[1].narrow(2, dy, height).narrow(3, dx, width);
      logits.push_back(q * (key + rel));
      values.push_back(parts[2].narrow(2, dy, height).narrow(3, dx, width));
    }
  }
  at::Tensor max_logit = logits[0].detach();
  for (size_t i = 1; i < logits.size(); ++i) max_logit = torch::maximum(max_logit, logits[i].detach());
  at::Tensor numerator, denominator;
  for (size_t i = 0; i < logits.size(); ++i) {
    const at::Tensor e = torch::exp(logits[i] - max_logit);
    numerator = i == 0 ? e * values[i] : numerator + e * values[i];
    denominator = i == 0 ? e : denominator + e;
  }
  return numerator / denominator;
}

}  // namespace carnet::models
