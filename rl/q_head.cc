#include "rl/q_head.h"

#include <ATen/ATen.h>
#include <ATen/CPUGeneratorImpl.h>

#include <cmath>

namespace carnet::rl {

namespace {

// [weight, bias] views of `buffer` per layer of widths in > ... > out.
std::vector<at::Tensor> LayerViews(const at::Tensor& buffer, int64_t in, const std::vector<int64_t>& widths) {
  std::vector<at::Tensor> views;
  int64_t offset = 0;
  for (const int64_t w : widths) {
    views.push_back(buffer.narrow(0, offset, w * in).view({w, in}));
    views.push_back(buffer.narrow(0, offset + w * in, w));
    offset += w * in + w;
    in = w;
  }
  return views;
}

}  // namespace

MlpQHead::MlpQHead(int64_t in, std::vector<int64_t> hidden, int64_t out) {
  hidden.push_back(out);
  int64_t size = 0, width = in;
  for (const int64_t w : hidden) {
    fan_in_.push_back(width);
    size += w * width + w;
    width = w;
  }
  flat_ = at::zeros({size}, at::kFloat);
  grad_ = at::zeros({size}, at::kFloat);
  params_ = LayerViews(flat_, in, hidden);
  grads_ = LayerViews(grad_, in, hidden);
}

void MlpQHead::InitLikeTorchLinear(uint64_t seed) {
  at::Generator gen = at::detail::createCPUGenerator(seed);
  for (size_t i = 0; i < fan_in_.size(); ++i) {
    const double bound = 1.0 / std::sqrt(static_cast<double>(fan_in_[i]));
    params_[2 * i].uniform_(-bound, bound, gen);      // weight
    params_[2 * i + 1].uniform_(-bound, bound, gen);  // bias
  }
}

at::Tensor MlpQHead::Forward(const at::Tensor& x, std::vector<at::Tensor>* layer_inputs) const {
  const size_t layers = fan_in_.size();
  at::Tensor h = x;
  for (size_t i = 0; i < layers; ++i) {
    if (layer_inputs != nullptr) layer_inputs->push_back(h);
    h = at::addmm(params_[2 * i + 1], h, params_[2 * i].t());
    if (i + 1 < layers) h = at::relu(h);
  }
  return h;
}

void MlpQHead::Backward(const std::vector<at::Tensor>& layer_inputs, at::Tensor grad_out) {
  for (size_t i = fan_in_.size(); i-- > 0;) {
    at::mm_out(grads_[2 * i], grad_out.t(), layer_inputs[i]);  // [out, B] x [B, in]
    at::sum_out(grads_[2 * i + 1], grad_out, {0});
    // Through the layer and the ReLU before it (whose output is this layer's input).
    if (i > 0) grad_out = at::threshold_backward(at::mm(grad_out, params_[2 * i]), layer_inputs[i], 0);
  }
}

double ClipGradNorm(at::Tensor& grad_flat, double max_norm) {
  const double norm = grad_flat.norm().item<double>();
  const double coef = max_norm / (norm + 1e-6);
  if (coef < 1) grad_flat.mul_(coef);
  return norm;
}

FlatAdam::FlatAdam(int64_t size, double learning_rate)
    : learning_rate_(learning_rate),
      exp_avg_(at::zeros({size}, at::kFloat)),
      exp_avg_sq_(at::zeros({size}, at::kFloat)),
      denom_(at::empty({size}, at::kFloat)) {}

// torch/csrc/api/src/optim/adam.cpp, term for term.
void FlatAdam::Step(at::Tensor& params, const at::Tensor& grad) {
  ++step_;
  const double bias_correction1 = 1 - std::pow(beta1_, static_cast<double>(step_));
  const double bias_correction2 = 1 - std::pow(beta2_, static_cast<double>(step_));
  exp_avg_.mul_(beta1_).add_(grad, 1 - beta1_);
  exp_avg_sq_.mul_(beta2_).addcmul_(grad, grad, 1 - beta2_);
  at::sqrt_out(denom_, exp_avg_sq_).div_(std::sqrt(bias_correction2)).add_(eps_);
  params.addcdiv_(exp_avg_, denom_, -learning_rate_ / bias_correction1);
}

}  // namespace carnet::rl
