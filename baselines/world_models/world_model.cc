#include "baselines/world_models/world_model.h"

#include <torch/nn.h>
#include <torch/utils.h>

#include "absl/strings/str_cat.h"
#include "models/freeze.h"
#include "core/status_macros.h"

namespace carnet::world_models {
namespace {

using models::CheckFrozen;
using models::FreezePrefixes;

// `window` is (B, T >= 2, ...) with `dims` dimensions (frames 5, latents 3),
// `conditioning` (B, T-1, conditioning_width) or undefined when that is 0.
absl::Status CheckWindow(const at::Tensor& window, int64_t dims, const at::Tensor& conditioning,
                         int conditioning_width, const char* what) {
  if (window.dim() != dims || window.size(1) < 2) {
    return absl::InvalidArgumentError(absl::StrCat(what, dims == 5 ? ": frames must be (B, T >= 2, 1, H, W)"
                                                                   : ": latents must be (B, T >= 2, L)",
                                                   ", got dim ", window.dim()));
  }
  if (conditioning_width == 0) {
    if (conditioning.defined()) {
      return absl::InvalidArgumentError(absl::StrCat(what, ": conditioning given but the MDN-RNN has none"));
    }
    return absl::OkStatus();
  }
  if (!conditioning.defined() || conditioning.dim() != 3 || conditioning.size(0) != window.size(0) ||
      conditioning.size(1) != window.size(1) - 1 || conditioning.size(2) != conditioning_width) {
    return absl::InvalidArgumentError(absl::StrCat(what, ": conditioning must be (B, T-1, ", conditioning_width,
                                                   ") = (", window.size(0), ", ", window.size(1) - 1, ", ",
                                                   conditioning_width, ")"));
  }
  return absl::OkStatus();
}

// [z_t, c_t] for t = 0..T-2.
at::Tensor RnnInputs(const at::Tensor& z, const at::Tensor& conditioning) {
  const at::Tensor head = z.slice(1, 0, z.size(1) - 1);
  return conditioning.defined() ? torch::cat({head, conditioning.to(head.dtype())}, -1) : head;
}

// The VAE's posterior for every frame: (B*T, L) mu and log-sigma.
Posterior EncodeFrames(WorldModelImpl& model, const at::Tensor& frames) {
  return model.vae()->Encode(frames.flatten(0, 1));
}

}  // namespace

WorldModelImpl::WorldModelImpl(models::Architecture arch, WorldModelOptions options)
    : options_(std::move(options)) {
  vae_ = register_module("vae", Vae(std::move(arch)));
  mdn_rnn_ = register_module("mdn_rnn", MdnRnn(MdnRnnOptions{.latent = vae_->latent_dim(),
                                                             .conditioning = options_.conditioning,
                                                             .hidden = options_.rnn_hidden,
                                                             .gaussians = options_.gaussians}));
  controller_ = register_module("controller", models::ImitationHead(feature_dim(), options_.controller));
}

std::vector<ParamRow> WorldModelsParamRows(const models::Architecture& arch, const WorldModelOptions& options,
                                           const std::string& prefix) {
  WorldModel model(arch, options);
  auto count = [](const torch::nn::Module& m) {
    int64_t n = 0;
    for (const at::Tensor& p : m.parameters()) n += p.numel();
    return n;
  };
  return {{prefix + ".vae", count(*model->vae())},
          {prefix + ".mdn_rnn", count(*model->mdn_rnn())},
          {prefix + ".controller", count(*model->controller())},
          {prefix, count(*model)}};
}

std::vector<std::string> FrozenPrefixes(WorldModelStage stage) {
  switch (stage) {
    case WorldModelStage::kVae:
      return {"mdn_rnn.", "controller."};
    case WorldModelStage::kMdnRnn:
      return {"vae.", "controller."};
    case WorldModelStage::kController:
      return {"vae.", "mdn_rnn."};
  }
  return {};
}

void PrepareStage(WorldModelImpl& model, WorldModelStage stage) {
  torch::nn::Module* trained = model.controller().ptr().get();
  if (stage == WorldModelStage::kVae) trained = model.vae().ptr().get();
  if (stage == WorldModelStage::kMdnRnn) trained = model.mdn_rnn().ptr().get();
  for (at::Tensor& p : trained->parameters()) p.requires_grad_(true);
  trained->train();
  const absl::Status frozen = FreezePrefixes(model, FrozenPrefixes(stage));
  TORCH_CHECK(frozen.ok(), frozen.ToString());  // the prefixes are this file's own names
}

absl::StatusOr<at::Tensor> SampleLatents(WorldModelImpl& model, const at::Tensor& frames, at::Generator& generator) {
  RETURN_IF_ERROR(CheckFrozen(*model.vae(), "SampleLatents: the VAE"));
  torch::NoGradGuard no_grad;
  const Posterior q = EncodeFrames(model, frames);
  return Reparameterise(q, generator).view({frames.size(0), frames.size(1), -1});
}

absl::StatusOr<at::Tensor> MdnRnnBatchLoss(WorldModelImpl& model, const at::Tensor& frames,
                                           const at::Tensor& conditioning, at::Generator& generator) {
  RETURN_IF_ERROR(CheckWindow(frames, 5, conditioning, model.options().conditioning, "MdnRnnBatchLoss"));
  ASSIGN_OR_RETURN(const at::Tensor z, SampleLatents(model, frames, generator));
  const MdnRnnOutput out = model.mdn_rnn()->Forward(RnnInputs(z, conditioning));
  return MixtureNegLogLikelihood(out.mixture, z.slice(1, 1, z.size(1))).mean();
}

absl::StatusOr<at::Tensor> ControllerFeatures(WorldModelImpl& model, const at::Tensor& frames,
                                              const at::Tensor& conditioning) {
  RETURN_IF_ERROR(CheckWindow(frames, 5, conditioning, model.options().conditioning, "ControllerFeatures"));
  RETURN_IF_ERROR(CheckFrozen(*model.vae(), "ControllerFeatures: the VAE"));
  torch::NoGradGuard no_grad;  // FromLatents checks the MDN-RNN
  return ControllerFeaturesFromLatents(model, EncodeFrames(model, frames).mu.view({frames.size(0), frames.size(1), -1}),
                                       conditioning);
}

absl::StatusOr<at::Tensor> ControllerFeaturesFromLatents(WorldModelImpl& model, const at::Tensor& z,
                                                         const at::Tensor& conditioning) {
  RETURN_IF_ERROR(CheckWindow(z, 3, conditioning, model.options().conditioning, "ControllerFeaturesFromLatents"));
  RETURN_IF_ERROR(CheckFrozen(*model.mdn_rnn(), "ControllerFeatures: the MDN-RNN"));
  torch::NoGradGuard no_grad;
  const MdnRnnOutput out = model.mdn_rnn()->Forward(RnnInputs(z, conditioning));
  // z of the last seen frame (T-2) and the state after it; frame T-1 is the label's.
  return torch::cat({z.select(1, z.size(1) - 2), out.hidden.select(1, out.hidden.size(1) - 1)}, -1);
}

at::Tensor KeepControllerInput(const at::Tensor& features, int64_t latent_dim, ControllerInput keep) {
  if (keep == ControllerInput::kZH) return features;
  at::Tensor kept = features.clone();
  if (keep == ControllerInput::kZ) kept.narrow(1, latent_dim, features.size(1) - latent_dim).zero_();
  if (keep == ControllerInput::kH) kept.narrow(1, 0, latent_dim).zero_();
  return kept;
}

absl::StatusOr<ControllerBatch> ControllerBatchLoss(WorldModelImpl& model, const at::Tensor& frames,
                                                    const at::Tensor& conditioning, const at::Tensor& labels,
                                                    const at::Tensor& class_weights) {
  ASSIGN_OR_RETURN(const at::Tensor features, ControllerFeatures(model, frames, conditioning));
  ControllerBatch batch;
  batch.logits = model.controller()->forward(features);
  auto options = torch::nn::functional::CrossEntropyFuncOptions();
  if (class_weights.defined()) options.weight(class_weights.to(batch.logits.dtype()));
  batch.loss = torch::nn::functional::cross_entropy(batch.logits, labels, options);
  batch.correct = batch.logits.argmax(-1).eq(labels).sum().item<int64_t>();
  return batch;
}

}  // namespace carnet::world_models
