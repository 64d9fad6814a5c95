#include "train/carnet_stages.h"

#include <torch/nn.h>
#include <torch/utils.h>

#include <functional>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/image_strip.h"
#include "core/status_macros.h"
#include "data/model_input.h"
#include "losses/ms_ssim.h"
#include "losses/sharpness.h"
#include "models/autoencoder.h"
#include "models/carnet.h"
#include "models/carnet_loss.h"
#include "models/controller.h"
#include "models/dream.h"
#include "train/frozen_feature_classifier.h"
#include "train/model_spec.h"
#include "train/stage_data.h"

namespace carnet::train {
namespace {

using torch::indexing::Slice;

constexpr int kSampleImages = 8;

// The model's sensor and action inputs for a batch, as the options need.
struct RecurrentInputs {
  at::Tensor sensors;  // (B, T, 4) scaled, or undefined
  at::Tensor actions;  // (B, T-1, 9) one-hot of the actions at frames 0..T-2, or undefined
};

RecurrentInputs InputsFor(const data::Batch& batch, const models::CarnetOptions& options,
                          const data::ActionClassOptions& classes, c10::Device device) {
  RecurrentInputs in;
  if (options.num_sensors > 0) in.sensors = data::ModelSensors(batch.sensors).to(device);
  if (options.num_actions > 0) {
    const at::Tensor taken = FrameActionClasses(batch.sensors, classes).index({Slice(), Slice(0, -1)});
    in.actions = torch::one_hot(taken, options.num_actions).to(torch::kFloat).to(device);
  }
  return in;
}

// 1 - MS-SSIM or MSE of images against targets (the one model.image_loss
// names, differentiable), and both measures as terms for the log: "ms_ssim"
// (MS-SSIM itself) and "mse", whichever the stage trains on.
at::Tensor ImageLossAndTerms(const at::Tensor& images, const at::Tensor& targets, const models::CarnetLossOptions& o,
                             std::map<std::string, double>* terms) {
  const bool mse_loss = o.image_loss == models::ImageLoss::kMse;
  const at::Tensor loss = mse_loss ? torch::mse_loss(images, targets) : losses::MsSsimLoss(images, targets, o.ms_ssim);
  double other;
  {
    torch::NoGradGuard no_grad;
    other = mse_loss ? losses::MsSsimLoss(images, targets, o.ms_ssim).item<double>()
                     : torch::mse_loss(images, targets).item<double>();
  }
  const double value = loss.item<double>();
  (*terms)["ms_ssim"] = 1.0 - (mse_loss ? other : value);
  (*terms)["mse"] = mse_loss ? value : other;
  return loss;
}

// "sharpness": the batch mean of each reconstruction's share of its target's
// gradient energy, the blur measure neither image loss trains on; and
// "gradient_ratio", the plain ratio of their gradient magnitudes, which
// counts artifacts as sharpness too (losses/sharpness.h). Evaluation passes
// only: they are for the tables, not the loss.
absl::Status AddSharpnessTerms(const at::Tensor& images, const at::Tensor& targets,
                               std::map<std::string, double>* terms) {
  ASSIGN_OR_RETURN(const at::Tensor sharpness, losses::SharpnessRatio(images, targets));
  ASSIGN_OR_RETURN(const at::Tensor gradient_ratio, losses::GradientMagnitudeRatio(images, targets));
  (*terms)["sharpness"] = sharpness.mean().item<double>();
  (*terms)["gradient_ratio"] = gradient_ratio.mean().item<double>();
  return absl::OkStatus();
}

// The reconstructions of `images` with every BatchNorm on the batch's own
// statistics (train mode), the running statistics left exactly as they were:
// beside the eval-mode ones, this shows how much of an evaluation's quality
// the running statistics cost (they lag the weights early in training).
at::Tensor BatchStatisticsForward(torch::nn::Module& model, const std::function<at::Tensor()>& forward) {
  torch::NoGradGuard no_grad;
  std::vector<at::Tensor> saved;
  for (const at::Tensor& b : model.buffers()) saved.push_back(b.clone());
  const bool was_training = model.is_training();
  model.train(true);
  at::Tensor out = forward();
  model.train(was_training);
  std::vector<at::Tensor> buffers = model.buffers();
  for (size_t i = 0; i < buffers.size(); ++i) buffers[i].copy_(saved[i]);
  return out;
}

// ---- ae_pretrain ------------------------------------------------------------

class AePretrainStage : public Stage {
 public:
  AePretrainStage(ModelSpec spec, std::unique_ptr<StageData> data, c10::Device device)
      : spec_(std::move(spec)), data_(std::move(data)), device_(device), model_(spec_.architecture) {
    model_->to(device);
  }
  std::shared_ptr<torch::nn::Module> model() override { return model_.ptr(); }
  absl::StatusOr<int64_t> BeginPass(Split split, int epoch) override { return data_->BeginPass(split, epoch); }
  absl::StatusOr<BatchOutput> NextBatch() override {
    ASSIGN_OR_RETURN(data::Batch batch, data_->Next());
    const at::Tensor images = batch.frames.flatten(0, 1).to(device_);  // (B, 1, 1, H, W) -> (B, 1, H, W)
    BatchOutput out;
    const at::Tensor recon = model_->forward(images);
    out.loss = ImageLossAndTerms(recon, images, spec_.loss, &out.terms);
    out.count = images.size(0);
    if (!torch::GradMode::is_enabled()) {  // evaluation: the blur measures, and MS-SSIM on batch statistics
      RETURN_IF_ERROR(AddSharpnessTerms(recon, images, &out.terms));
      const at::Tensor batch_stats = BatchStatisticsForward(*model_, [&] { return model_->forward(images); });
      out.terms["ms_ssim_batch_stats"] = 1.0 - losses::MsSsimLoss(batch_stats, images, spec_.loss.ms_ssim).item<double>();
    }
    return out;
  }
  absl::Status WriteArtifacts(const std::string& run_dir) override {
    ASSIGN_OR_RETURN(std::unique_ptr<data::Loader> loader, data_->OrderedLoader(Split::kTest, kSampleImages));
    ASSIGN_OR_RETURN(data::Batch batch, loader->Next());
    const at::Tensor images = batch.frames.flatten(0, 1).to(device_);
    RETURN_IF_ERROR(WriteFrameStrip(run_dir + "/samples/reconstructions/ae.png", {images, model_->forward(images)}));
    // The same weights on the strip's own batch statistics, for comparison.
    const at::Tensor batch_stats = BatchStatisticsForward(*model_, [&] { return model_->forward(images); });
    return WriteFrameStrip(run_dir + "/samples/reconstructions/ae_batch_stats.png", {images, batch_stats});
  }

 private:
  ModelSpec spec_;
  std::unique_ptr<StageData> data_;
  c10::Device device_;
  models::Autoencoder model_;
};

// ---- carnet_joint -----------------------------------------------------------

class CarnetJointStage : public Stage {
 public:
  CarnetJointStage(ModelSpec spec, std::unique_ptr<StageData> data, c10::Device device)
      : spec_(std::move(spec)), data_(std::move(data)), device_(device), model_(spec_.architecture, spec_.carnet) {
    model_->to(device);
  }
  std::shared_ptr<torch::nn::Module> model() override { return model_.ptr(); }
  std::string warm_start_prefix(const std::string& source_kind) const override {
    return source_kind == "ae_pretrain" ? "autoencoder." : "";
  }
  absl::StatusOr<int64_t> BeginPass(Split split, int epoch) override { return data_->BeginPass(split, epoch); }
  absl::StatusOr<BatchOutput> NextBatch() override {
    ASSIGN_OR_RETURN(data::Batch batch, data_->Next());
    const at::Tensor frames = batch.frames.to(device_);
    const RecurrentInputs in = InputsFor(batch, spec_.carnet, data_->options().classes, device_);
    const models::CarnetOutput out = model_->forward(frames, in.sensors, in.actions);
    const models::CarnetLosses l = models::CarnetLoss(out, frames, in.sensors, spec_.loss);
    BatchOutput result;
    result.loss = l.total;
    result.count = frames.size(0);
    result.terms["ae"] = l.ae.item<double>();
    result.terms["pred"] = l.pred.item<double>();
    result.terms["latent"] = l.latent.item<double>();
    if (l.sensors.defined()) result.terms["sensors"] = l.sensors.item<double>();
    if (!torch::GradMode::is_enabled()) {  // evaluation: both image measures and the blur measures of the reconstructions
      torch::NoGradGuard no_grad;
      const at::Tensor targets = frames.flatten(0, 1);
      std::map<std::string, double> recon;
      ImageLossAndTerms(out.recon_images, targets, spec_.loss, &recon);
      result.terms["ms_ssim"] = recon["ms_ssim"];
      result.terms["mse"] = recon["mse"];
      RETURN_IF_ERROR(AddSharpnessTerms(out.recon_images, targets, &result.terms));
    }
    return result;
  }
  absl::Status WriteArtifacts(const std::string& run_dir) override {
    ASSIGN_OR_RETURN(std::unique_ptr<data::Loader> loader, data_->OrderedLoader(Split::kTest, 1));
    ASSIGN_OR_RETURN(data::Batch batch, loader->Next());
    const at::Tensor frames = batch.frames.to(device_);  // (1, T, 1, H, W)
    const RecurrentInputs in = InputsFor(batch, spec_.carnet, data_->options().classes, device_);
    const models::CarnetOutput out = model_->forward(frames, in.sensors, in.actions);
    // Row 1: frames 1..T-1; row 2: their reconstructions; row 3: the predictions from the frames before.
    const at::Tensor next = frames[0].index({Slice(1, torch::indexing::None)});
    const at::Tensor recon = out.recon_images.index({Slice(1, torch::indexing::None)});
    RETURN_IF_ERROR(WriteFrameStrip(run_dir + "/samples/predictions/joint.png", {next, recon, out.pred_images[0]}));
    if (spec_.carnet.num_sensors > 0 || spec_.carnet.num_actions > 0) return absl::OkStatus();  // no dream without them
    ASSIGN_OR_RETURN(models::Dream dream, models::DreamCarnet(*model_, frames[0], {}));
    return WriteFrameStrip(run_dir + "/samples/dreams/joint.png", {frames[0], dream.frames});
  }

 private:
  ModelSpec spec_;
  std::unique_ptr<StageData> data_;
  c10::Device device_;
  models::Carnet model_;
};

// ---- imitation --------------------------------------------------------------

class ImitationStage : public ClassifierStage<Stage> {
 public:
  // options.features: "predictions", the paper's [l(T-2|T-3), l(T-1|T-2)];
  // probes: "codes", [z(T-3), z(T-2)], and "code_and_prediction",
  // [z(T-2), l(T-1|T-2)] (models::ControllerInput).
  static const FeatureChoices<models::ControllerInput>& Features() {
    static const auto* choices = new FeatureChoices<models::ControllerInput>{
        {"predictions", models::ControllerInput::kPredictions},
        {"codes", models::ControllerInput::kCodes},
        {"code_and_prediction", models::ControllerInput::kCodeAndPrediction}};
    return *choices;
  }

  ImitationStage(ModelSpec spec, std::unique_ptr<StageData> data, const ClassifierSettings& settings,
                 c10::Device device)
      : spec_(std::move(spec)),
        model_(models::Carnet(spec_.architecture, spec_.carnet), models::ControllerOptions()) {
    model_->to(device);
    const models::ControllerInput input = Features().at(settings.features).second;
    classifier_ = std::make_unique<FrozenFeatureClassifier>(
        std::move(data),
        [this, device, input](const data::Batch& batch) -> absl::StatusOr<at::Tensor> {
          const RecurrentInputs in = InputsFor(batch, spec_.carnet, classifier_->data().options().classes, device);
          return model_->Features(batch.frames.to(device), in.sensors, in.actions, input);
        },
        [this](const at::Tensor& features) { return model_->head()->forward(features); }, spec_.class_weights,
        settings.cache_features, settings.shuffle_seed, device);
  }
  std::shared_ptr<torch::nn::Module> model() override { return model_.ptr(); }
  std::vector<std::string> frozen_prefixes() const override { return {"backbone."}; }
  std::string warm_start_prefix(const std::string& source_kind) const override {
    return source_kind == "carnet_joint" ? "backbone." : "";
  }

 private:
  ModelSpec spec_;
  models::ImitationController model_;
};

// ---- registration -----------------------------------------------------------

}  // namespace

absl::Status RegisterCarnetStages(StageRegistry& registry) {
  StageKind ae{"ae_pretrain", MakeStageDefaults(PretrainSchedule(), RealStageOptions(SampleView::kSingleFrames)),
               RealStageFactory<AePretrainStage>(SampleView::kSingleFrames)};
  StageKind joint{"carnet_joint", MakeStageDefaults(RecurrentSchedule(), RealStageOptions(SampleView::kWindows)),
                  RealStageFactory<CarnetJointStage>(SampleView::kWindows)};
  StageKind imitation{"imitation",
                      MakeStageDefaults(ControllerSchedule(),
                                        ClassifierStageOptions(FeatureNames(ImitationStage::Features()))),
                      RealStageFactory<ImitationStage, /*kClassifier=*/true>(SampleView::kWindows)};
  for (StageKind* kind : {&ae, &joint, &imitation}) RETURN_IF_ERROR(registry.Add(std::move(*kind)));
  return absl::OkStatus();
}

}  // namespace carnet::train
