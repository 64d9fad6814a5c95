#include "baselines/world_models/dream.h"

#include <torch/torch.h>

#include "absl/strings/str_cat.h"

namespace carnet::world_models {
namespace {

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

// (1, n, A) copies of the held action's one-hot; undefined without actions.
at::Tensor HeldAction(int64_t actions, int action, int64_t n, const at::Tensor& like) {
  if (actions == 0) return {};
  at::Tensor one_hot = torch::zeros({1, n, actions}, like.options());
  one_hot.select(2, action).fill_(1.0);
  return one_hot;
}

at::Tensor WithAction(const at::Tensor& z, const at::Tensor& action) {
  return action.defined() ? torch::cat({z, action.slice(1, 0, z.size(1))}, -1) : z;
}

}  // namespace

absl::StatusOr<Dream> DreamWorldModel(WorldModelImpl& model, const at::Tensor& window, const DreamOptions& options,
                                      at::Generator& generator) {
  const int64_t actions = model.options().conditioning;
  if (auto s = CheckDream(window, options, actions, "DreamWorldModel"); !s.ok()) return s;
  if (options.temperature < 0) {
    return absl::InvalidArgumentError(absl::StrCat("DreamWorldModel: temperature must be >= 0, got ", options.temperature));
  }
  torch::NoGradGuard no_grad;
  model.eval();
  const at::Tensor z = model.vae()->Encode(window).mu.unsqueeze(0);  // (1, T, L)
  const at::Tensor action = HeldAction(actions, options.action, z.size(1), z);
  MdnRnnOutput out = model.mdn_rnn()->Forward(WithAction(z, action));
  std::vector<at::Tensor> dreamed;
  for (int i = 0; i < options.steps; ++i) {
    const MixtureParams last = {out.mixture.log_pi.select(1, -1), out.mixture.mu.select(1, -1),
                                out.mixture.log_sigma.select(1, -1)};
    const at::Tensor next = SampleMixture(last, options.temperature, generator);  // (1, L)
    dreamed.push_back(next);
    if (i + 1 < options.steps) out = model.mdn_rnn()->Forward(WithAction(next.unsqueeze(1), action), out.state);
  }
  Dream dream;
  dream.latents = torch::cat(dreamed, 0);
  dream.frames = model.vae()->Decode(dream.latents);
  return dream;
}

absl::StatusOr<Dream> DreamCarnet(models::CarnetImpl& model, const at::Tensor& window, const DreamOptions& options) {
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

std::vector<cv::Mat> ToGrayImages(const at::Tensor& frames) {
  const at::Tensor bytes =
      (frames.detach().to(torch::kCPU, torch::kFloat).clamp(0.0, 1.0) * 255.0).round().to(torch::kUInt8).contiguous();
  std::vector<cv::Mat> images;
  for (int64_t i = 0; i < bytes.size(0); ++i) {
    const at::Tensor image = bytes[i][0].contiguous();
    images.push_back(cv::Mat(static_cast<int>(image.size(0)), static_cast<int>(image.size(1)), CV_8UC1,
                             image.data_ptr<uint8_t>())
                         .clone());
  }
  return images;
}

}  // namespace carnet::world_models
