#include "models/dream.h"

#include <torch/types.h>
#include <torch/utils.h>

#include "absl/strings/str_cat.h"

namespace carnet::models {

absl::Status CheckDream(const at::Tensor& window, const DreamOptions& options, int64_t actions, const char* what) {
  if (window.dim() != 4 || window.size(0) < 1) {
    return absl::InvalidArgumentError(absl::StrCat(what, ": the window must be (T >= 1, 1, H, W), got dim ",
                                                   window.dim()));
  }
  if (options.steps < 1) return absl::InvalidArgumentError(absl::StrCat(what, ": steps must be >= 1, got ", options.steps));
  if (actions == 0 && options.action != -1) {
    return absl::InvalidArgumentError(absl::StrCat(what, ": action ", options.action, " given to an unconditioned model"));
  }
  if (actions > 0 && (options.action < 0 || options.action >= actions)) {
    return absl::InvalidArgumentError(absl::StrCat(what, ": the model is conditioned on ", actions,
                                                   " actions; action must be in [0, ", actions, "), got ",
                                                   options.action));
  }
  return absl::OkStatus();
}

at::Tensor HeldAction(int64_t actions, int action, int64_t n, const at::Tensor& like) {
  if (actions == 0) return {};
  at::Tensor one_hot = torch::zeros({1, n, actions}, like.options());
  one_hot.select(2, action).fill_(1.0);
  return one_hot;
}

absl::StatusOr<Dream> DreamCarnet(CarnetImpl& model, const at::Tensor& window, const DreamOptions& options) {
  if (model.options().num_sensors > 0) {
    return absl::InvalidArgumentError("DreamCarnet: sensor-fused CARNets need a sensor history; dream unsupported");
  }
  const int64_t actions = model.options().num_actions;
  if (auto s = CheckDream(window, options, actions, "DreamCarnet"); !s.ok()) return s;
  torch::NoGradGuard no_grad;
  model.eval();
  const int64_t t = window.size(0);
  at::Tensor states = model.autoencoder()->Encode(window).unsqueeze(0);  // (1, T, L)
  const at::Tensor action = HeldAction(actions, options.action, t + options.steps, states);
  // Re-running the whole sequence keeps an LSTM's cell state right too; the
  // sequences are short.
  for (int i = 0; i < options.steps; ++i) {
    const int64_t n = states.size(1);
    const at::Tensor out = model.Recur(states, action.defined() ? action.slice(1, 0, n) : at::Tensor());
    states = torch::cat({states, out.slice(1, n - 1, n)}, 1);
  }
  Dream dream;
  dream.latents = states.squeeze(0).slice(0, t);
  dream.frames = model.autoencoder()->Decode(dream.latents);
  return dream;
}

}  // namespace carnet::models
