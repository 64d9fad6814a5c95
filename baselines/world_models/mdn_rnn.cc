#include "baselines/world_models/mdn_rnn.h"

#include <cmath>
#include <tuple>

#include <torch/nn.h>

namespace carnet::world_models {

MdnRnnImpl::MdnRnnImpl(MdnRnnOptions options) : options_(options) {
  lstm_ = register_module(
      "lstm", torch::nn::LSTM(torch::nn::LSTMOptions(options.latent + options.conditioning, options.hidden)
                                  .num_layers(1)
                                  .batch_first(true)));
  head_ = register_module(
      "head", torch::nn::Linear(options.hidden, (2 * options.latent + 1) * options.gaussians));
}

MdnRnnOutput MdnRnnImpl::Forward(const at::Tensor& inputs, const std::optional<LstmState>& state) {
  TORCH_CHECK(inputs.dim() == 3 && inputs.size(2) == options_.latent + options_.conditioning,
              "MdnRnn: inputs must be [B, T, ", options_.latent + options_.conditioning, "], got ",
              inputs.sizes());
  c10::optional<std::tuple<at::Tensor, at::Tensor>> hx;
  if (state.has_value()) hx = std::make_tuple(state->h, state->c);
  auto [hidden, last] = lstm_->forward(inputs, hx);
  MdnRnnOutput out;
  out.mixture = Head(hidden);
  out.hidden = hidden;
  out.state = {std::get<0>(last), std::get<1>(last)};
  return out;
}

MixtureParams MdnRnnImpl::Head(const at::Tensor& hidden) {
  const int64_t g = options_.gaussians;
  const int64_t l = options_.latent;
  const at::Tensor raw = head_->forward(hidden);
  std::vector<int64_t> lead(hidden.sizes().begin(), hidden.sizes().end() - 1);
  std::vector<int64_t> per_dim = lead;
  per_dim.push_back(g);
  per_dim.push_back(l);
  const auto parts = raw.split_with_sizes({g, g * l, g * l}, -1);
  MixtureParams m;
  m.log_pi = torch::log_softmax(parts[0], -1);
  m.mu = parts[1].reshape(per_dim);
  m.log_sigma = parts[2].reshape(per_dim);
  return m;
}

at::Tensor MixtureNegLogLikelihood(const MixtureParams& mixture, const at::Tensor& target) {
  static const double kHalfLog2Pi = 0.5 * std::log(2.0 * M_PI);
  const at::Tensor z = target.unsqueeze(-2);  // [..., 1, L] against [..., G, L]
  const at::Tensor standardised = (z - mixture.mu) * torch::exp(-mixture.log_sigma);
  const at::Tensor log_normal = (-0.5 * standardised.square() - mixture.log_sigma - kHalfLog2Pi).sum(-1);
  return -torch::logsumexp(mixture.log_pi + log_normal, -1);
}

at::Tensor SampleMixture(const MixtureParams& mixture, double temperature, at::Generator& generator) {
  TORCH_CHECK(temperature >= 0.0, "SampleMixture: temperature must be >= 0, got ", temperature);
  const int64_t g = mixture.log_pi.size(-1);
  const int64_t l = mixture.mu.size(-1);
  const at::Tensor log_pi = mixture.log_pi.detach().reshape({-1, g}).to(torch::kCPU, torch::kFloat);
  at::Tensor component;  // [N]
  if (temperature == 0.0) {
    component = log_pi.argmax(-1);
  } else {
    const at::Tensor probs = torch::softmax(log_pi / temperature, -1);
    component = torch::multinomial(probs, 1, /*replacement=*/false, generator).squeeze(-1);
  }
  const auto device = mixture.mu.device();
  std::vector<int64_t> shape(mixture.mu.sizes().begin(), mixture.mu.sizes().end() - 2);
  shape.push_back(l);
  const at::Tensor index = component.to(device).view({-1, 1, 1}).expand({-1, 1, l});
  const at::Tensor mu = mixture.mu.reshape({-1, g, l}).gather(1, index).squeeze(1);
  if (temperature == 0.0) return mu.reshape(shape);
  const at::Tensor sigma = mixture.log_sigma.reshape({-1, g, l}).gather(1, index).squeeze(1).exp();
  const at::Tensor eps =
      torch::randn(mu.sizes(), generator, torch::TensorOptions().dtype(mu.scalar_type())).to(device);
  return (mu + sigma * std::sqrt(temperature) * eps).reshape(shape);
}

}  // namespace carnet::world_models
