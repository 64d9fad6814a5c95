#include "rl/driving_backbone.h"

#include <torch/nn.h>
#include <c10/core/InferenceMode.h>
#include <torch/utils.h>

#include "absl/strings/str_cat.h"
#include "models/freeze.h"
#include "baselines/world_models/world_model.h"
#include "core/status_macros.h"
#include "data/action_classes.h"
#include "data/model_input.h"
#include "models/carnet.h"
#include "models/controller.h"
#include "models/state_dict.h"
#include "xxhash.h"

namespace carnet::rl {
namespace {

bool HasPrefix(const TensorDict& dict, const std::string& prefix) {
  const auto it = dict.lower_bound(prefix);
  return it != dict.end() && it->first.compare(0, prefix.size(), prefix) == 0;
}

// fc.{0,2,4,6}.{weight,bias} of an ImitationHead under `prefix`, in layer
// order; empty when the dict has none.
absl::StatusOr<std::vector<at::Tensor>> HeadWeights(const TensorDict& dict, const std::string& prefix,
                                                    const std::string& origin) {
  std::vector<at::Tensor> out;
  if (!HasPrefix(dict, prefix)) return out;
  for (int layer = 0; HasPrefix(dict, absl::StrCat(prefix, layer, ".")); layer += 2) {
    for (const char* part : {"weight", "bias"}) {
      ASSIGN_OR_RETURN(at::Tensor t, GetTensor(dict, absl::StrCat(prefix, layer, ".", part), origin));
      out.push_back(t.to(torch::kFloat).clone());
    }
  }
  return out;
}

}  // namespace

absl::StatusOr<BackboneKind> ParseBackboneKind(absl::string_view name) {
  if (name == "carnet") return BackboneKind::kCarnet;
  if (name == "world_models") return BackboneKind::kWorldModels;
  return absl::InvalidArgumentError(
      absl::StrCat("backbone: \"", std::string(name), "\" is not one of carnet, world_models"));
}

std::string BackboneKindName(BackboneKind kind) {
  return kind == BackboneKind::kCarnet ? "carnet" : "world_models";
}

struct DrivingBackbone::Impl {
  BackboneKind kind;
  int input_size = 0;
  int64_t feature_dim = 0;
  models::ImitationController carnet{nullptr};
  world_models::WorldModel world_model{nullptr};
  std::vector<at::Tensor> imitation_head;

  torch::nn::Module& module() {
    return kind == BackboneKind::kCarnet ? static_cast<torch::nn::Module&>(*carnet->backbone())
                                         : static_cast<torch::nn::Module&>(*world_model);
  }
};

DrivingBackbone::DrivingBackbone(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
DrivingBackbone::~DrivingBackbone() = default;

absl::StatusOr<std::unique_ptr<DrivingBackbone>> DrivingBackbone::Create(BackboneKind kind,
                                                                         const models::Architecture& arch,
                                                                         const TensorDict& weights,
                                                                         const std::string& origin,
                                                                         const BackboneOptions& backbone_options) {
  auto impl = std::make_unique<Impl>();
  impl->kind = kind;
  impl->input_size = arch.input_size;
  if (kind == BackboneKind::kCarnet) {
    models::CarnetOptions options;
    options.num_sensors = data::kNumModelSensors;
    options.recurrent = backbone_options.recurrent;
    impl->carnet = models::ImitationController(models::Carnet(arch, options));
    if (HasPrefix(weights, "backbone.")) {  // an ImitationController: take its CARNet, keep its head
      RETURN_IF_ERROR(
          models::LoadStateDict(*impl->carnet->backbone(), models::SubDict(weights, "backbone."), {}, origin));
      ASSIGN_OR_RETURN(impl->imitation_head, HeadWeights(weights, "imitation.fc.", origin));
    } else {
      RETURN_IF_ERROR(models::LoadStateDict(*impl->carnet->backbone(), weights, {}, origin));
    }
    impl->feature_dim = 2 * impl->carnet->backbone()->latent_dim();
  } else {
    world_models::WorldModelOptions options;
    options.conditioning = data::kNumActionClasses;
    options.rnn_hidden = backbone_options.wm_rnn_hidden;
    options.gaussians = backbone_options.wm_gaussians;
    impl->world_model = world_models::WorldModel(arch, options);
    RETURN_IF_ERROR(models::LoadStateDict(*impl->world_model, weights, {}, origin));
    ASSIGN_OR_RETURN(impl->imitation_head, HeadWeights(weights, "controller.fc.", origin));
    impl->feature_dim = impl->world_model->feature_dim();
  }
  // Frozen as a whole (ImitationController froze its backbone already; this
  // also covers the WM controller, which DQN replaces).
  models::Freeze(impl->module());
  return std::unique_ptr<DrivingBackbone>(new DrivingBackbone(std::move(impl)));
}

BackboneKind DrivingBackbone::kind() const { return impl_->kind; }
int DrivingBackbone::input_size() const { return impl_->input_size; }
int64_t DrivingBackbone::feature_dim() const { return impl_->feature_dim; }
const std::vector<at::Tensor>& DrivingBackbone::imitation_head() const { return impl_->imitation_head; }

absl::StatusOr<at::Tensor> DrivingBackbone::Features(const BackboneWindow& window) {
  c10::InferenceMode inference;  // frozen: no autograd bookkeeping at all
  if (impl_->kind == BackboneKind::kCarnet) {
    if (!window.sensors.defined() || window.sensors.dim() != 3 || window.sensors.size(2) != data::kNumModelSensors) {
      return absl::InvalidArgumentError("carnet backbone: sensors must be (B, T, 4)");
    }
    if (window.latents.defined()) return impl_->carnet->FeaturesFromLatents(window.latents, window.sensors);
    return impl_->carnet->Features(window.frames, window.sensors);
  }
  if (window.latents.defined()) {
    return world_models::ControllerFeaturesFromLatents(*impl_->world_model, window.latents, window.actions);
  }
  return world_models::ControllerFeatures(*impl_->world_model, window.frames, window.actions);
}

at::Tensor DrivingBackbone::Encode(const at::Tensor& frames) {
  c10::InferenceMode inference;  // frozen: no autograd bookkeeping at all
  if (impl_->kind == BackboneKind::kCarnet) return impl_->carnet->backbone()->autoencoder()->Encode(frames);
  return impl_->world_model->vae()->Encode(frames).mu;
}

std::vector<at::Tensor> DrivingBackbone::StateTensors() const {
  torch::nn::Module& m = impl_->module();
  std::vector<at::Tensor> all = m.parameters();
  for (const at::Tensor& b : m.buffers()) all.push_back(b);
  return all;
}

std::string TensorsHash(const std::vector<at::Tensor>& tensors) {
  XXH64_state_t* state = XXH64_createState();
  XXH64_reset(state, 0);
  for (const at::Tensor& t : tensors) {
    const at::Tensor c = t.contiguous().cpu();
    const std::string header = absl::StrCat(c.toString(), c.sizes().vec().size(), ":");
    XXH64_update(state, header.data(), header.size());
    for (int64_t s : c.sizes()) XXH64_update(state, &s, sizeof(s));
    XXH64_update(state, c.data_ptr(), c.numel() * c.element_size());
  }
  const uint64_t h = XXH64_digest(state);
  XXH64_freeState(state);
  return absl::StrCat(absl::Hex(h, absl::kZeroPad16));
}

}  // namespace carnet::rl
