#include "models/carnet.h"

#include <torch/nn.h>

namespace carnet::models {

using torch::indexing::Slice;

CarnetImpl::CarnetImpl(Architecture arch, CarnetOptions options) : options_(options) {
  autoencoder_ = register_module("autoencoder", Autoencoder(std::move(arch)));
  const int64_t state = state_dim();
  const int64_t input = state + options_.num_actions;
  if (options_.recurrent == RecurrentKind::kGru) {
    gru_ = register_module("rnn", torch::nn::GRU(torch::nn::GRUOptions(input, state).batch_first(true)));
  } else {
    lstm_ = register_module("rnn", torch::nn::LSTM(torch::nn::LSTMOptions(input, state).batch_first(true)));
  }
  if (options_.num_sensors > 0) {
    sensor_encoder_ =
        register_module("sensor_encoder", torch::nn::Linear(options_.num_sensors, options_.num_sensors));
    sensor_head_ = register_module("sensor_head", torch::nn::Linear(options_.num_sensors, options_.num_sensors));
  }
}

at::Tensor CarnetImpl::Recur(const at::Tensor& states, const at::Tensor& actions) {
  const at::Tensor h0 = states.select(1, 0).unsqueeze(0).contiguous();  // (1, B, D)
  TORCH_CHECK(options_.num_actions == 0 || actions.defined(), "CARNet: this model needs actions (B, T-1, ",
              options_.num_actions, ")");
  const at::Tensor input = options_.num_actions > 0 ? torch::cat({states, actions.to(states.dtype())}, 2) : states;
  if (gru_) return std::get<0>(gru_->forward(input, h0));
  return std::get<0>(lstm_->forward(input, std::make_tuple(h0, torch::zeros_like(h0))));
}

CarnetOutput CarnetImpl::PredictLatents(const at::Tensor& frames, const at::Tensor& sensors,
                                        const at::Tensor& actions) {
  TORCH_CHECK(frames.dim() == 5 && frames.size(1) >= 2, "CARNet: frames must be (B, T>=2, C, H, W), got ",
              frames.sizes());
  return PredictFromLatents(autoencoder_->Encode(frames.flatten(0, 1)).view({frames.size(0), frames.size(1), latent_dim()}),
                            sensors, actions);
}

CarnetOutput CarnetImpl::PredictFromLatents(const at::Tensor& latents, const at::Tensor& sensors,
                                            const at::Tensor& actions) {
  TORCH_CHECK(latents.dim() == 3 && latents.size(1) >= 2 && latents.size(2) == latent_dim(),
              "CARNet: latents must be (B, T>=2, ", latent_dim(), "), got ", latents.sizes());
  TORCH_CHECK((options_.num_sensors > 0) == sensors.defined(), "CARNet: sensors must be given iff num_sensors > 0");
  const int64_t steps = latents.size(1);
  const int64_t latent = latent_dim();
  CarnetOutput out;
  out.latents = latents;
  at::Tensor states = out.latents;
  if (sensor_encoder_) states = torch::cat({states, sensor_encoder_(sensors.to(states.dtype()))}, 2);
  const at::Tensor predicted = Recur(states.index({Slice(), Slice(0, steps - 1)}), actions);
  out.pred_latents = predicted.index({"...", Slice(0, latent)});
  if (sensor_head_) out.pred_sensors = sensor_head_(predicted.index({"...", Slice(latent, torch::indexing::None)}));
  return out;
}

CarnetOutput CarnetImpl::forward(const at::Tensor& frames, const at::Tensor& sensors, const at::Tensor& actions) {
  CarnetOutput out = PredictLatents(frames, sensors, actions);
  const int64_t batch = frames.size(0), steps = frames.size(1);
  out.recon_images = autoencoder_->Decode(out.latents.flatten(0, 1));
  const at::Tensor pred = autoencoder_->Decode(out.pred_latents.flatten(0, 1));
  out.pred_images = pred.view({batch, steps - 1, pred.size(1), pred.size(2), pred.size(3)});
  return out;
}

}  // namespace carnet::models
