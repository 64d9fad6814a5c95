#include "baselines/world_models/dream.h"

#include <torch/types.h>
#include <torch/utils.h>

#include "absl/strings/str_cat.h"

namespace carnet::world_models {
namespace {

using models::CheckDream;
using models::HeldAction;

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

}  // namespace carnet::world_models
