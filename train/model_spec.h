// The "model" and "data" sections of a run spec, checked and turned into the
// options of models/ and baselines/ (one place, so every stage kind reads
// them the same way). Errors name the key and the value, e.g.
// "model.rnn: \"rnn\" is not \"gru\" or \"lstm\"".
#ifndef CARNET_TRAIN_MODEL_SPEC_H_
#define CARNET_TRAIN_MODEL_SPEC_H_

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "baselines/world_models/vae.h"
#include "baselines/world_models/world_model.h"
#include "core/status_macros.h"
#include "data/action_classes.h"
#include "data/windows.h"
#include "models/architecture.h"
#include "models/carnet.h"
#include "models/carnet_loss.h"
#include "train/spec.h"
#include "train/stage.h"
#include "train/stage_data.h"

namespace carnet::train {

struct ModelSpec {
  models::Architecture architecture;
  models::CarnetOptions carnet;             // rnn, sensor fusion, action conditioning
  models::CarnetLossOptions loss;           // form, image loss, MS-SSIM levels
  std::vector<float> class_weights;         // empty: none (the reference code)
  world_models::WorldModelOptions world_model;
  world_models::VaeLossOptions wm_vae;      // the World Models VAE's loss
  int image_size() const { return architecture.input_size; }
};

// model.architecture (a built-in name), rnn ("gru"|"lstm"), sensors,
// actions, loss_form ("code"|"paper"), image_loss ("ms_ssim"|"mse"),
// ms_ssim_levels (at most what the image size allows), class_weights (empty
// or 9), wm_rnn_hidden, wm_gaussians (the MDN-RNN: 256 and 5 in the World
// Models paper and code), wm_reconstruction ("sse"|"ms_ssim"|"mse"),
// wm_kl_tolerance, wm_kl_weight (the VAE's loss; the defaults, "sse", 0.5
// and 1, are the World Models authors': world_models::VaeLossOptions). World Models is
// conditioned on the previous actions with `actions`, else on the sensors
// with `sensors`, else on nothing.
absl::StatusOr<ModelSpec> ParseModelSpec(const Json& model);

struct DataSpec {
  std::string dataset;
  std::vector<std::string> cameras;  // of the windowed stages
  data::WindowSpec window;
  data::ActionClassOptions classes;
  int64_t max_examples = 0;
  bool verify = false;
  // The seed of the split by episode (data/splits.h); 0: the run's own
  // "data/split" stream (each run seed its own split).
  uint64_t split_seed = 0;
};

absl::StatusOr<DataSpec> ParseDataSpec(const Json& data);

// "stage \"<name>\" (<kind>)": how errors name a stage.
std::string StageWhere(const StageContext& ctx);

// The data a stage trains on: options.dataset if the stage gives one, else
// data.dataset; for single frames options.cameras (empty: every camera),
// for windows data.cameras; frames resized to `image_size`; the run's
// "data/split" stream and the stage's shuffle stream.
StageDataOptions MakeStageDataOptions(const StageContext& ctx, const DataSpec& data, SampleView view, int image_size);

// SPEC 3's schedules (batch, lr, weight decay, epochs, patience lr/es) as
// stage defaults, shared by CARNet's stages and their World Models
// counterparts so that the comparison differs in the model only:
// pre-training (AE, VAE), the recurrent stage (joint, MDN-RNN) and the
// imitation controller.
const Json& PretrainSchedule();
const Json& RecurrentSchedule();
const Json& ControllerSchedule();

// The options of a real stage kind: "dataset" (every kind), "cameras"
// (single-frame views).
Json RealStageOptions(SampleView view);
// What a classifier (controller) kind's head can read: each name that
// options.features accepts, with the kind's own selector; the first is the
// paper's input and the default, the others are probes that say where a
// controller's accuracy comes from. One table, so that a name and what it
// selects cannot drift apart.
template <typename Input>
using FeatureChoices = std::vector<std::pair<std::string, Input>>;

template <typename Input>
std::vector<std::string> FeatureNames(const FeatureChoices<Input>& choices) {
  std::vector<std::string> names;
  for (const auto& choice : choices) names.push_back(choice.first);
  return names;
}

// The options of a classifier kind, on windows: "dataset",
// "cache_features" (true) and "features", one of `feature_names`, the first
// by default.
Json ClassifierStageOptions(const std::vector<std::string>& feature_names);

// A classifier stage's settings from its options and context.
struct ClassifierSettings {
  bool cache_features = true;
  size_t features = 0;  // the index of options.features in the kind's FeatureChoices
  uint64_t shuffle_seed = 0;
};

// Opens a stage's data (errors name the stage and the dataset).
absl::StatusOr<std::unique_ptr<StageData>> OpenStageData(const StageContext& ctx, SampleView view, int image_size);

// options.features looked up in `feature_names` (the error names the stage,
// the key, the value and the choices).
absl::StatusOr<ClassifierSettings> ParseClassifierSettings(const StageContext& ctx,
                                                          const std::vector<std::string>& feature_names);

// The factory of a real stage kind: the run's model spec and the stage's
// data in `view`, then StageT(spec, data, device). A classifier kind
// (ClassifierStageOptions(FeatureNames(StageT::Features()))) gets its
// settings too:
// StageT(spec, data, settings, device).
template <typename StageT, bool kClassifier = false>
StageFactory RealStageFactory(SampleView view) {
  return [view](const StageContext& ctx) -> absl::StatusOr<std::unique_ptr<Stage>> {
    ASSIGN_OR_RETURN(ModelSpec spec, ParseModelSpec(ctx.run->model));
    if constexpr (kClassifier) {
      ASSIGN_OR_RETURN(ClassifierSettings settings, ParseClassifierSettings(ctx, FeatureNames(StageT::Features())));
      ASSIGN_OR_RETURN(auto data, OpenStageData(ctx, view, spec.image_size()));
      return std::unique_ptr<Stage>(new StageT(std::move(spec), std::move(data), settings, ctx.device));
    } else {
      ASSIGN_OR_RETURN(auto data, OpenStageData(ctx, view, spec.image_size()));
      return std::unique_ptr<Stage>(new StageT(std::move(spec), std::move(data), ctx.device));
    }
  };
}

}  // namespace carnet::train

#endif  // CARNET_TRAIN_MODEL_SPEC_H_
