#include "rl/q_head.h"

#include <ATen/ATen.h>
#include <ATen/CPUGeneratorImpl.h>

#include <cmath>
#include <utility>

namespace carnet::rl {

MlpQHead::MlpQHead(int64_t in, std::vector<int64_t> hidden, int64_t out) {
  hidden.push_back(out);
  int64_t offset = 0, width = in;
  for (const int64_t w : hidden) {
    layers_.push_back({width, w, offset});
    offset += w * width + w;
    width = w;
  }
  flat_ = at::zeros({offset}, at::kFloat);
}

void MlpQHead::InitLikeTorchLinear(uint64_t seed) {
  at::Generator gen = at::detail::createCPUGenerator(seed);
  const std::vector<at::Tensor> views = Parameters();
  for (size_t i = 0; i < layers_.size(); ++i) {
    const double bound = 1.0 / std::sqrt(static_cast<double>(layers_[i].in));
    at::Tensor weight = views[2 * i], bias = views[2 * i + 1];
    weight.uniform_(-bound, bound, gen);
    bias.uniform_(-bound, bound, gen);
  }
}

std::vector<at::Tensor> MlpQHead::Views(const at::Tensor& buffer) const {
  std::vector<at::Tensor> views;
  for (const Layer& l : layers_) {
    views.push_back(buffer.narrow(0, l.offset, l.out * l.in).view({l.out, l.in}));
    views.push_back(buffer.narrow(0, l.offset + l.out * l.in, l.out));
  }
  return views;
}

at::Tensor MlpQHead::Forward(const at::Tensor& x, std::vector<at::Tensor>* layer_inputs) const {
  const std::vector<at::Tensor> params = Parameters();
  at::Tensor h = x;
  for (size_t i = 0; i < layers_.size(); ++i) {
    if (layer_inputs != nullptr) layer_inputs->push_back(h);
    h = at::addmm(params[2 * i + 1], h, params[2 * i].t());
    if (i + 1 < layers_.size()) h = at::relu(h);
  }
  return h;
}

void MlpQHead::Backward(const std::vector<at::Tensor>& layer_inputs, at::Tensor grad_out,
                        at::Tensor& grad_flat) const {
  const std::vector<at::Tensor> params = Parameters();
  std::vector<at::Tensor> grads = Views(grad_flat);
  for (size_t i = layers_.size(); i-- > 0;) {
    at::mm_out(grads[2 * i], grad_out.t(), layer_inputs[i]);  // [out, B] x [B, in]
    at::sum_out(grads[2 * i + 1], grad_out, {0});
    // Through the layer and the ReLU before it (whose output is this layer's input).
    if (i > 0) grad_out = at::threshold_backward(at::mm(grad_out, params[2 * i]), layer_inputs[i], 0);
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
      exp_avg_sq_(at::zeros({size}, at::kFloat)) {}

// torch/csrc/api/src/optim/adam.cpp, term for term.
void FlatAdam::Step(at::Tensor& params, const at::Tensor& grad) {
  ++step_;
  const double bias_correction1 = 1 - std::pow(beta1_, static_cast<double>(step_));
  const double bias_correction2 = 1 - std::pow(beta2_, static_cast<double>(step_));
  exp_avg_.mul_(beta1_).add_(grad, 1 - beta1_);
  exp_avg_sq_.mul_(beta2_).addcmul_(grad, grad, 1 - beta2_);
  const at::Tensor denom = (exp_avg_sq_.sqrt() / std::sqrt(bias_correction2)).add_(eps_);
  params.addcdiv_(exp_avg_, denom, -learning_rate_ / bias_correction1);
}

}  // namespace carnet::rl
