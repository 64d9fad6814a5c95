// The DQN's Q head trained without autograd: a ReLU MLP whose weights and
// biases live in one flat float buffer, a hand-written backward, gradient
// norm clipping and Adam on flat buffers. Why: at batch 64 the learner
// update of this 58k-parameter head was dominated by per-op dispatch and
// autograd bookkeeping (about 150 ATen ops: three forwards, the graph's
// backward, clip_grad_norm_ and Adam over eight tensors), not by arithmetic.
// Here one update is about 40 ops, the GEMMs as before.
//
// The forward is torch.nn.Linear's own op (at::addmm(bias, x, weight.t())
// then ReLU), so Q values equal those of a torch::nn::Sequential with the
// same weights bitwise; the backward and Adam follow torch's formulas (equal
// within float rounding, not bitwise: rl/q_head_test.cc compares them).
#ifndef CARNET_RL_Q_HEAD_H_
#define CARNET_RL_Q_HEAD_H_

#include <cstdint>
#include <vector>

#include <ATen/core/Tensor.h>

namespace carnet::rl {

class MlpQHead {
 public:
  // in > hidden... > out, zero weights and gradient; see InitLikeTorchLinear.
  MlpQHead(int64_t in, std::vector<int64_t> hidden, int64_t out);
  // The per-layer views share the buffers: a copy would alias them.
  MlpQHead(const MlpQHead&) = delete;
  MlpQHead& operator=(const MlpQHead&) = delete;
  MlpQHead(MlpQHead&&) = default;
  MlpQHead& operator=(MlpQHead&&) = default;

  // torch.nn.Linear's initialisation (uniform +-1/sqrt(fan_in) for weight,
  // then bias, layer by layer) from a private generator seeded with `seed`:
  // the same bits as MakeHead-style Sequentials built with that generator.
  void InitLikeTorchLinear(uint64_t seed);

  int64_t num_parameters() const { return flat_.numel(); }
  // Every weight and bias, one contiguous float32 buffer, and the gradient
  // Backward writes, in the same layout.
  const at::Tensor& flat() const { return flat_; }
  at::Tensor& flat() { return flat_; }
  const at::Tensor& grad() const { return grad_; }
  at::Tensor& grad() { return grad_; }
  // [weight0, bias0, weight1, bias1, ...] (torch.nn.Sequential's order) as
  // views of flat() and of grad().
  const std::vector<at::Tensor>& Parameters() const { return params_; }
  const std::vector<at::Tensor>& Gradients() const { return grads_; }

  // Q values [B, out] of features [B, in] (float32, no gradients).
  at::Tensor Forward(const at::Tensor& x) const { return Forward(x, nullptr); }
  // The same, recording each layer's input (x, then every ReLU output) for Backward.
  at::Tensor Forward(const at::Tensor& x, std::vector<at::Tensor>* layer_inputs) const;
  // Overwrites grad() with d loss / d parameters for `grad_out` = d loss / d Q
  // of the recorded forward.
  void Backward(const std::vector<at::Tensor>& layer_inputs, at::Tensor grad_out);

 private:
  std::vector<int64_t> fan_in_;  // per layer
  at::Tensor flat_, grad_;
  std::vector<at::Tensor> params_, grads_;  // views, made once
};

// torch.nn.utils.clip_grad_norm_ (L2) on one flat gradient: scales it by
// max_norm / (norm + 1e-6) when that is below 1; returns the norm before.
double ClipGradNorm(at::Tensor& grad_flat, double max_norm);

// torch.optim.Adam (no weight decay, no amsgrad) on one flat parameter buffer.
class FlatAdam {
 public:
  FlatAdam(int64_t size, double learning_rate);
  void Step(at::Tensor& params, const at::Tensor& grad);

  // The whole state, for checkpoints.
  at::Tensor& exp_avg() { return exp_avg_; }
  at::Tensor& exp_avg_sq() { return exp_avg_sq_; }
  int64_t& step() { return step_; }

 private:
  double learning_rate_;
  double beta1_ = 0.9, beta2_ = 0.999, eps_ = 1e-8;  // torch's defaults
  at::Tensor exp_avg_, exp_avg_sq_;
  // sqrt(v) / sqrt(1 - beta2^t) + eps, kept: a fresh buffer of this size each
  // step goes back to the OS when freed (glibc trims the heap), so every
  // step paid page faults for it.
  at::Tensor denom_;
  int64_t step_ = 0;
};

}  // namespace carnet::rl

#endif  // CARNET_RL_Q_HEAD_H_
