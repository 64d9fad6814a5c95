#include "train/model_spec.h"

#include <algorithm>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "core/status_macros.h"
#include "data/model_input.h"
#include "data/splits.h"
#include "losses/ms_ssim.h"
#include "models/architecture.h"

namespace carnet::train {
namespace {

absl::Status Invalid(const std::string& key, const std::string& message) {
  return absl::InvalidArgumentError(absl::StrCat(key, ": ", message));
}

}  // namespace

absl::StatusOr<ModelSpec> ParseModelSpec(const Json& model) {
  ModelSpec spec;
  const std::string arch_name = model.at("architecture").get<std::string>();
  auto arch = models::BuiltinArchitecture(arch_name);
  if (!arch.ok()) return Invalid("model.architecture", std::string(arch.status().message()));
  spec.architecture = *arch;

  const std::string rnn = model.at("rnn").get<std::string>();
  if (rnn != "gru" && rnn != "lstm") return Invalid("model.rnn", absl::StrCat("\"", rnn, "\" is not \"gru\" or \"lstm\""));
  spec.carnet.recurrent = rnn == "gru" ? models::RecurrentKind::kGru : models::RecurrentKind::kLstm;
  const bool sensors = model.at("sensors").get<bool>(), actions = model.at("actions").get<bool>();
  spec.carnet.num_sensors = sensors ? data::kNumModelSensors : 0;
  spec.carnet.num_actions = actions ? data::kNumActionClasses : 0;

  const std::string form = model.at("loss_form").get<std::string>();
  if (form != "code" && form != "paper") {
    return Invalid("model.loss_form", absl::StrCat("\"", form, "\" is not \"code\" or \"paper\""));
  }
  spec.loss.form = form == "code" ? models::CarnetLossForm::kReference : models::CarnetLossForm::kPaper;
  const std::string image_loss = model.at("image_loss").get<std::string>();
  if (image_loss != "ms_ssim" && image_loss != "mse") {
    return Invalid("model.image_loss", absl::StrCat("\"", image_loss, "\" is not \"ms_ssim\" or \"mse\""));
  }
  spec.loss.image_loss = image_loss == "ms_ssim" ? models::ImageLoss::kMsSsim : models::ImageLoss::kMse;
  const int levels = model.at("ms_ssim_levels").get<int>();
  const int max_levels = losses::MaxLevelsFor(spec.image_size(), spec.image_size());
  if (levels < 1 || levels > max_levels) {
    return Invalid("model.ms_ssim_levels", absl::StrCat(levels, " is not in 1..", max_levels, " (the most ",
                                                        spec.image_size(), "x", spec.image_size(), " images allow)"));
  }
  spec.loss.ms_ssim.levels = levels;

  spec.class_weights = model.at("class_weights").get<std::vector<float>>();
  if (!spec.class_weights.empty() && spec.class_weights.size() != data::kNumActionClasses) {
    return Invalid("model.class_weights",
                   absl::StrCat("has ", spec.class_weights.size(), " weights; give none or ", data::kNumActionClasses));
  }
  for (float w : spec.class_weights) {
    if (!(w >= 0)) return Invalid("model.class_weights", absl::StrCat("weight ", w, " is not >= 0"));
  }

  spec.world_model.conditioning = actions ? data::kNumActionClasses : sensors ? data::kNumModelSensors : 0;
  spec.world_model.rnn_hidden = model.at("wm_rnn_hidden").get<int>();
  spec.world_model.gaussians = model.at("wm_gaussians").get<int>();
  if (spec.world_model.rnn_hidden < 1) return Invalid("model.wm_rnn_hidden", "must be >= 1");
  if (spec.world_model.gaussians < 1) return Invalid("model.wm_gaussians", "must be >= 1");
  // The World Models VAE's loss: its authors' by default (world_models::VaeLossOptions).
  const std::string reconstruction = model.at("wm_reconstruction").get<std::string>();
  if (reconstruction == "sse") {
    spec.wm_vae.reconstruction = world_models::ReconstructionLoss::kSse;
  } else if (reconstruction == "ms_ssim") {
    spec.wm_vae.reconstruction = world_models::ReconstructionLoss::kMsSsim;
  } else if (reconstruction == "mse") {
    spec.wm_vae.reconstruction = world_models::ReconstructionLoss::kMse;
  } else {
    return Invalid("model.wm_reconstruction",
                   absl::StrCat("\"", reconstruction, "\" is not \"sse\", \"ms_ssim\" or \"mse\""));
  }
  spec.wm_vae.ms_ssim = spec.loss.ms_ssim;
  spec.wm_vae.kl_tolerance = model.at("wm_kl_tolerance").get<double>();
  if (!(spec.wm_vae.kl_tolerance >= 0)) return Invalid("model.wm_kl_tolerance", "must be >= 0");
  spec.wm_vae.kl_weight = model.at("wm_kl_weight").get<double>();
  if (!(spec.wm_vae.kl_weight >= 0)) return Invalid("model.wm_kl_weight", "must be >= 0");
  return spec;
}

absl::StatusOr<DataSpec> ParseDataSpec(const Json& data) {
  DataSpec spec;
  spec.dataset = data.at("dataset").get<std::string>();
  spec.cameras = data.at("cameras").get<std::vector<std::string>>();
  if (spec.cameras.empty()) return Invalid("data.cameras", "name at least one camera");
  spec.window.num_frames = data.at("window").get<int>();
  spec.window.delta = data.at("delta").get<int>();
  // The controller reads the last two predictions, which needs 3 frames.
  if (spec.window.num_frames < 3) return Invalid("data.window", absl::StrCat(spec.window.num_frames, " is not >= 3"));
  if (spec.window.delta < 1) return Invalid("data.delta", absl::StrCat(spec.window.delta, " is not >= 1"));
  spec.classes.coasting_as_braking = data.at("coasting_quirk").get<bool>();
  spec.max_examples = data.at("max_examples").get<int64_t>();
  if (spec.max_examples < 0) return Invalid("data.max_examples", "must be >= 0");
  spec.verify = data.at("verify").get<bool>();
  spec.split_seed = data.at("split_seed").get<uint64_t>();
  return spec;
}

std::string StageWhere(const StageContext& ctx) {
  return absl::StrCat("stage \"", ctx.stage->name, "\" (", ctx.stage->kind, ")");
}

StageDataOptions MakeStageDataOptions(const StageContext& ctx, const DataSpec& data, SampleView view, int image_size) {
  const Json& o = ctx.stage->options;
  StageDataOptions d;
  d.dataset = data.dataset;
  if (o.contains("dataset") && !o.at("dataset").get<std::string>().empty()) d.dataset = o.at("dataset").get<std::string>();
  d.view = view;
  if (view == SampleView::kWindows) {
    d.cameras = data.cameras;
  } else if (o.contains("cameras")) {
    d.cameras = o.at("cameras").get<std::vector<std::string>>();
  }
  d.window = data.window;
  d.classes = data.classes;
  d.max_examples = data.max_examples;
  d.verify = data.verify;
  d.batch_size = ctx.stage->batch_size;
  d.image_size = image_size;
  d.max_eval_batches = static_cast<int>(ctx.stage->max_eval_batches);
  d.split_seed = data.split_seed != 0 ? data.split_seed : ctx.seeds->Seed(data::kSplitSeedName);
  d.shuffle_seed = ctx.shuffle_seed;
  return d;
}

const Json& PretrainSchedule() {
  static const Json* s = new Json{{"batch_size", 64}, {"epochs", 200}, {"patience_lr", 10}, {"patience_es", 20},
                                  {"optimizer", {{"lr", 1e-4}, {"weight_decay", 1e-4}}}};
  return *s;
}

const Json& RecurrentSchedule() {
  static const Json* s = new Json{{"batch_size", 32}, {"epochs", 100}, {"patience_lr", 5}, {"patience_es", 12},
                                  {"optimizer", {{"lr", 1e-4}, {"weight_decay", 1e-4}}}};
  return *s;
}

const Json& ControllerSchedule() {
  static const Json* s = new Json{{"batch_size", 64}, {"epochs", 250}, {"patience_lr", 8}, {"patience_es", 20},
                                  {"optimizer", {{"lr", 1e-3}, {"weight_decay", 1e-6}}}};
  return *s;
}

Json RealStageOptions(SampleView view) {
  Json o{{"dataset", ""}};
  if (view == SampleView::kSingleFrames) o["cameras"] = Json{{"$array_of", "string"}, {"default", Json::array()}};
  return o;
}

Json ClassifierStageOptions(const std::vector<std::string>& feature_names) {
  Json o = RealStageOptions(SampleView::kWindows);
  o["cache_features"] = true;
  o["features"] = feature_names.at(0);
  return o;
}

absl::StatusOr<ClassifierSettings> ParseClassifierSettings(const StageContext& ctx,
                                                          const std::vector<std::string>& feature_names) {
  ClassifierSettings settings;
  settings.cache_features = ctx.stage->options.at("cache_features").get<bool>();
  settings.shuffle_seed = ctx.shuffle_seed;
  const std::string features = ctx.stage->options.at("features").get<std::string>();
  const auto found = std::find(feature_names.begin(), feature_names.end(), features);
  if (found == feature_names.end()) {
    return absl::InvalidArgumentError(absl::StrCat(StageWhere(ctx), ": options.features: \"", features,
                                                   "\" is not one of \"", absl::StrJoin(feature_names, "\", \""),
                                                   "\""));
  }
  settings.features = static_cast<size_t>(found - feature_names.begin());
  return settings;
}

absl::StatusOr<std::unique_ptr<StageData>> OpenStageData(const StageContext& ctx, SampleView view, int image_size) {
  auto data = ParseDataSpec(ctx.run->data);
  if (!data.ok()) return absl::InvalidArgumentError(absl::StrCat(StageWhere(ctx), ": ", data.status().message()));
  return StageData::Open(MakeStageDataOptions(ctx, *data, view, image_size), StageWhere(ctx));
}

}  // namespace carnet::train
