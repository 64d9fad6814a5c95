#include "train/world_model_stages.h"

#include <torch/nn.h>

#include <ATen/CPUGeneratorImpl.h>

#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "baselines/world_models/dream.h"
#include "baselines/world_models/vae.h"
#include "baselines/world_models/world_model.h"
#include "core/seeding.h"
#include "core/image_strip.h"
#include "core/status_macros.h"
#include "data/model_input.h"
#include "train/frozen_feature_classifier.h"
#include "train/health.h"
#include "train/model_spec.h"
#include "train/stage_data.h"

namespace carnet::train {
namespace {

using torch::indexing::Slice;
using world_models::WorldModelStage;

constexpr int kSampleImages = 8;

// c_t for t = 0..T-2, (B, T-1, C), or undefined without conditioning.
at::Tensor Conditioning(const data::Batch& batch, const world_models::WorldModelOptions& o,
                        const data::ActionClassOptions& classes, c10::Device device) {
  if (o.conditioning == 0) return {};
  if (o.conditioning == data::kNumActionClasses) {
    const at::Tensor taken = FrameActionClasses(batch.sensors, classes).index({Slice(), Slice(0, -1)});
    return torch::one_hot(taken, o.conditioning).to(torch::kFloat).to(device);
  }
  return data::ModelSensors(batch.sensors).index({Slice(), Slice(0, -1)}).to(device);
}

at::Generator& DefaultGenerator() {
  static at::Generator generator = at::detail::getDefaultCPUGenerator();
  return generator;
}

// What the three kinds share: the whole WorldModel and its data.
class WorldModelStageBase : public Stage {
 public:
  WorldModelStageBase(WorldModelStage which, ModelSpec spec, c10::Device device)
      : which_(which), spec_(std::move(spec)), device_(device), model_(spec_.architecture, spec_.world_model) {
    model_->to(device);
  }
  std::shared_ptr<torch::nn::Module> model() override { return model_.ptr(); }
  std::vector<std::string> frozen_prefixes() const override { return world_models::FrozenPrefixes(which_); }

 protected:
  // Draws for the VAE and the target z: torch's generator on the CPU, which
  // the engine checkpoints (CUDA draws would need their own).
  at::Generator& generator() { return DefaultGenerator(); }

  WorldModelStage which_;
  ModelSpec spec_;
  c10::Device device_;
  world_models::WorldModel model_;
};

// ---- wm_vae -----------------------------------------------------------------

class VaeStage : public WorldModelStageBase {
 public:
  VaeStage(ModelSpec spec, std::unique_ptr<StageData> data, c10::Device device)
      : WorldModelStageBase(WorldModelStage::kVae, std::move(spec), device), data_(std::move(data)) {
    loss_ = spec_.wm_vae;
  }
  absl::StatusOr<int64_t> BeginPass(Split split, int epoch) override { return data_->BeginPass(split, epoch); }
  absl::StatusOr<BatchOutput> NextBatch() override {
    ASSIGN_OR_RETURN(data::Batch batch, data_->Next());
    const at::Tensor images = batch.frames.flatten(0, 1).to(device_);
    const world_models::VaeLoss l = world_models::VaeBatchLoss(model_->vae(), images, loss_, generator());
    BatchOutput out;
    out.loss = l.total;
    out.count = images.size(0);
    out.terms["reconstruction"] = l.reconstruction.item<double>();
    out.terms["kl"] = l.kl.item<double>();
    return out;
  }
  absl::Status WriteArtifacts(const std::string& run_dir) override {
    ASSIGN_OR_RETURN(std::unique_ptr<data::Loader> loader, data_->OrderedLoader(Split::kTest, kSampleImages));
    ASSIGN_OR_RETURN(data::Batch batch, loader->Next());
    const at::Tensor images = batch.frames.flatten(0, 1).to(device_);
    at::Generator sample_generator = at::detail::createCPUGenerator(1);
    const world_models::VaeOutput out = model_->vae()->Forward(images, sample_generator);  // eval: z = mu
    return WriteFrameStrip(run_dir + "/samples/reconstructions/vae.png", {images, out.reconstruction});
  }
  absl::StatusOr<std::vector<HealthCheck>> Health(const Json& best) override {
    const int latent = model_->vae()->latent_dim();
    // Collapsed posteriors carry ~1e-4 nats per dimension; a working VAE
    // under the reference loss 0.2 or more (train/real_stages_test). The
    // bound is a tenth of the reference's free-bits floor (0.5): below the
    // floor the KL costs nothing, so a VAE may rest there or under it.
    HealthCheck kl{"kl_per_dim", best.at("val_kl").get<double>() / latent, 0.05, true,
                   "mean KL(q(z|x) || N(0, I)) per latent dimension on the validation split, nats; a collapsed "
                   "posterior carries almost none (bound: a tenth of the reference's free-bits floor of 0.5)"};
    // The decoder's spread across inputs against the inputs' own: a
    // decoder that ignores z draws the same image for every input (ratio 0).
    ASSIGN_OR_RETURN(std::unique_ptr<data::Loader> loader, data_->SpacedLoader(Split::kTest, kSpreadImages));
    ASSIGN_OR_RETURN(data::Batch batch, loader->Next());
    const at::Tensor images = batch.frames.flatten(0, 1).to(device_);
    at::Generator eval_generator = at::detail::createCPUGenerator(1);
    const at::Tensor recon = model_->vae()->Forward(images, eval_generator).reconstruction;  // eval: z = mu
    const double spread = ReconstructionSpread(recon, images);
    HealthCheck differ{"reconstruction_spread", spread, 0.1, true,
                       "std over test images of the reconstructions / std over the same images of the inputs "
                       "(mean over pixels); a decoder that ignores its input gives 0"};
    return std::vector<HealthCheck>{kl, differ};
  }

 private:
  static constexpr int kSpreadImages = 64;
  std::unique_ptr<StageData> data_;
  world_models::VaeLossOptions loss_;
};

// ---- wm_mdnrnn --------------------------------------------------------------

class MdnRnnStage : public WorldModelStageBase {
 public:
  MdnRnnStage(ModelSpec spec, std::unique_ptr<StageData> data, c10::Device device)
      : WorldModelStageBase(WorldModelStage::kMdnRnn, std::move(spec), device), data_(std::move(data)) {}
  absl::StatusOr<int64_t> BeginPass(Split split, int epoch) override { return data_->BeginPass(split, epoch); }
  absl::StatusOr<BatchOutput> NextBatch() override {
    ASSIGN_OR_RETURN(data::Batch batch, data_->Next());
    const at::Tensor frames = batch.frames.to(device_);
    const at::Tensor c = Conditioning(batch, spec_.world_model, data_->options().classes, device_);
    BatchOutput out;
    ASSIGN_OR_RETURN(out.loss, world_models::MdnRnnBatchLoss(*model_, frames, c, generator()));
    out.count = frames.size(0);
    return out;
  }
  absl::Status WriteArtifacts(const std::string& run_dir) override {
    ASSIGN_OR_RETURN(std::unique_ptr<data::Loader> loader, data_->OrderedLoader(Split::kTest, 1));
    ASSIGN_OR_RETURN(data::Batch batch, loader->Next());
    const at::Tensor window = batch.frames[0].to(device_);
    models::DreamOptions options;
    // An action-conditioned model dreams holding the window's last action.
    if (spec_.world_model.conditioning == data::kNumActionClasses) options.action = batch.labels[0].item<int>();
    if (spec_.world_model.conditioning != 0 && options.action < 0) return absl::OkStatus();  // sensors: no dream
    at::Generator dream_generator = at::detail::createCPUGenerator(1);
    ASSIGN_OR_RETURN(models::Dream dream, world_models::DreamWorldModel(*model_, window, options, dream_generator));
    return WriteFrameStrip(run_dir + "/samples/dreams/mdnrnn.png", {window, dream.frames});
  }
  absl::StatusOr<std::vector<HealthCheck>> Health(const Json& best) override {
    // A model that predicts nothing assigns the next z the density of the
    // prior N(0, I): its NLL is that distribution's entropy, 0.5 L (1 + ln 2 pi).
    const double entropy = 0.5 * model_->vae()->latent_dim() * (1 + std::log(2 * M_PI));
    return std::vector<HealthCheck>{
        {"nll_over_prior_entropy", best.at("val_loss").get<double>() / entropy, 0.95, false,
         absl::StrCat("validation NLL of the next z / the entropy of N(0, I) in its ", model_->vae()->latent_dim(),
                      " dimensions (", absl::StrFormat("%.2f", entropy),
                      " nats); a model that predicts nothing sits at 1")}};
  }

 private:
  std::unique_ptr<StageData> data_;
};

// ---- wm_controller ----------------------------------------------------------

class ControllerStage : public ClassifierStage<WorldModelStageBase> {
 public:
  // options.features: "z_h", the paper's [z, h]; "z" and "h", probes that
  // zero the other part (world_models::KeepControllerInput), so that the head
  // keeps its width and says what each part carries.
  static const FeatureChoices<world_models::ControllerInput>& Features() {
    static const auto* choices = new FeatureChoices<world_models::ControllerInput>{
        {"z_h", world_models::ControllerInput::kZH},
        {"z", world_models::ControllerInput::kZ},
        {"h", world_models::ControllerInput::kH}};
    return *choices;
  }

  ControllerStage(ModelSpec spec, std::unique_ptr<StageData> data, const ClassifierSettings& settings,
                  c10::Device device)
      : ClassifierStage(WorldModelStage::kController, std::move(spec), device) {
    const world_models::ControllerInput keep = Features().at(settings.features).second;
    classifier_ = std::make_unique<FrozenFeatureClassifier>(
        std::move(data),
        [this, keep](const data::Batch& batch) -> absl::StatusOr<at::Tensor> {
          const at::Tensor c = Conditioning(batch, spec_.world_model, classifier_->data().options().classes, device_);
          ASSIGN_OR_RETURN(const at::Tensor features,
                           world_models::ControllerFeatures(*model_, batch.frames.to(device_), c));
          return world_models::KeepControllerInput(features, model_->vae()->latent_dim(), keep);
        },
        [this](const at::Tensor& features) { return model_->controller()->forward(features); }, spec_.class_weights,
        settings.cache_features, settings.shuffle_seed, device);
  }
};

// ---- registration -----------------------------------------------------------

}  // namespace

absl::Status RegisterWorldModelStages(StageRegistry& registry) {
  StageKind vae{"wm_vae",
                MakeStageDefaults(PretrainSchedule(), RealStageOptions(SampleView::kSingleFrames)),
                RealStageFactory<VaeStage>(SampleView::kSingleFrames)};
  StageKind mdn_rnn{"wm_mdnrnn", MakeStageDefaults(RecurrentSchedule(), RealStageOptions(SampleView::kWindows)),
                    RealStageFactory<MdnRnnStage>(SampleView::kWindows)};
  StageKind control{"wm_controller",
                    MakeStageDefaults(ControllerSchedule(),
                                      ClassifierStageOptions(FeatureNames(ControllerStage::Features()))),
                    RealStageFactory<ControllerStage, /*kClassifier=*/true>(SampleView::kWindows)};
  for (StageKind* kind : {&vae, &mdn_rnn, &control}) RETURN_IF_ERROR(registry.Add(std::move(*kind)));
  return absl::OkStatus();
}

}  // namespace carnet::train
