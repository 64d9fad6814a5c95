// The World Models MDN-RNN (SPEC 1.5): an LSTM over [z_t, c_t] (latent plus an
// optional conditioning vector: previous-action one-hot or sensors) whose
// hidden state parameterises p(z_{t+1}) as a mixture of G diagonal Gaussians.
// The mixture weights are shared across latent dimensions (one pi_k per
// component), so the head is Linear(hidden -> (2L+1)*G).
#ifndef CARNET_BASELINES_WORLD_MODELS_MDN_RNN_H_
#define CARNET_BASELINES_WORLD_MODELS_MDN_RNN_H_

#include <cstdint>
#include <optional>

#include <ATen/core/Generator.h>
#include <ATen/core/Tensor.h>
#include <torch/nn/module.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/modules/rnn.h>
#include <torch/nn/pimpl.h>

namespace carnet::world_models {

struct MdnRnnOptions {
  int64_t latent = 128;      // L
  int64_t conditioning = 0;  // width appended to z at each step (9 for action one-hot, 0 for none)
  int64_t hidden = 256;      // LSTM hidden size
  int64_t gaussians = 5;     // G
};

// p(z) = sum_k pi_k prod_d N(z_d | mu_kd, sigma_kd), for every leading index.
struct MixtureParams {
  at::Tensor log_pi;     // [..., G], normalised (log-softmax)
  at::Tensor mu;         // [..., G, L]
  at::Tensor log_sigma;  // [..., G, L]
};

// LSTM state, each [1, B, hidden] (one layer).
struct LstmState {
  at::Tensor h;
  at::Tensor c;
};

struct MdnRnnOutput {
  MixtureParams mixture;  // leading dims [B, T]: the prediction of z_{t+1}
  at::Tensor hidden;      // [B, T, hidden]: h after consuming step t (what a controller reads)
  LstmState state;        // state after the last step, to continue a rollout
};

class MdnRnnImpl : public torch::nn::Module {
 public:
  explicit MdnRnnImpl(MdnRnnOptions options);

  // `inputs` [B, T, L + conditioning]; `state` defaults to zeros.
  MdnRnnOutput Forward(const at::Tensor& inputs, const std::optional<LstmState>& state = std::nullopt);

  // The mixture head alone: hidden [..., hidden] -> mixture with leading dims [...].
  // Output layout of the Linear: [G log-weights | G*L means | G*L log-sigmas].
  MixtureParams Head(const at::Tensor& hidden);

  const MdnRnnOptions& options() const { return options_; }

 private:
  MdnRnnOptions options_;
  torch::nn::LSTM lstm_{nullptr};
  torch::nn::Linear head_{nullptr};
};
TORCH_MODULE(MdnRnn);

// -log p(target) for each leading index ([...]), computed with log-sum-exp
// over the components so that far-away targets do not underflow to log(0).
// `target` is [..., L].
at::Tensor MixtureNegLogLikelihood(const MixtureParams& mixture, const at::Tensor& target);

// A draw z ~ p with temperature tau (Ha & Schmidhuber): component k ~
// softmax(log_pi / tau), then z = mu_k + sigma_k * sqrt(tau) * eps. tau = 0 is
// the deterministic limit: the most likely component's mean. All randomness
// comes from `generator` (a CPU generator; results are moved to mu's device).
at::Tensor SampleMixture(const MixtureParams& mixture, double temperature, at::Generator& generator);

}  // namespace carnet::world_models

#endif  // CARNET_BASELINES_WORLD_MODELS_MDN_RNN_H_
