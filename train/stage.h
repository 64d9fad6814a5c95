// The one interface every training stage implements (SPEC 3: AE
// pre-training, joint CARNet, imitation, the World Models stages, and a toy
// regression for tests). A stage owns its model (including any frozen parts
// it carries) and its data; the engine (train/engine.h) owns everything else:
// shuffling, optimiser, schedule, checkpoints, metrics and resume.
#ifndef CARNET_TRAIN_STAGE_H_
#define CARNET_TRAIN_STAGE_H_

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <ATen/core/Tensor.h>
#include <c10/core/Device.h>
#include <torch/nn/module.h>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/pt_file.h"
#include "core/seeding.h"
#include "train/spec.h"

namespace carnet::train {

enum class Split { kTrain, kValidation, kTest };
const char* SplitName(Split split);

// What one batch gave.
struct BatchOutput {
  at::Tensor loss;        // scalar mean over the batch; differentiable when training
  int64_t count = 0;      // examples in the batch (weights the epoch averages)
  int64_t correct = -1;   // correctly classified examples; -1 where the stage has no accuracy
  std::map<std::string, double> terms;  // parts of the loss for the log, e.g. {"ae": .., "pred": ..}
};

// One check of a finished stage for a degenerate solution: a posterior
// collapsed onto the prior, a decoder or a sequence model that ignores its
// input, a classifier no better than answering the majority class. Recorded
// in the stage's result ("health"); the reports flag a run that fails one
// instead of averaging it in silently.
struct HealthCheck {
  std::string name;  // e.g. "kl_per_dim"
  double value = 0;
  double bound = 0;
  bool at_least = true;  // healthy when value >= bound (else value <= bound)
  std::string what;      // what is measured and where the bound comes from, one line
  bool ok() const { return at_least ? value >= bound : value <= bound; }
};

class Stage {
 public:
  virtual ~Stage() = default;

  // The whole model of this stage, frozen parts included; its parameter and
  // buffer names are the checkpoint keys.
  virtual std::shared_ptr<torch::nn::Module> model() = 0;

  // Name prefixes of the submodules that stay frozen (no gradient, eval mode,
  // so BN statistics do not move either), e.g. {"backbone."}.
  virtual std::vector<std::string> frozen_prefixes() const { return {}; }

  // Where the weights of an earlier stage of kind `source_kind` go in this
  // model (init_from): every tensor "x" of the earlier stage is loaded into
  // "<prefix>x" (e.g. an autoencoder into a CARNet's "autoencoder.").
  virtual std::string warm_start_prefix(const std::string& source_kind) const {
    (void)source_kind;
    return "";
  }

  // True when the validation metric is accuracy (higher is better), as for
  // the imitation controller; otherwise it is the loss (lower is better).
  virtual bool selects_by_accuracy() const { return false; }

  // Starts pass `epoch` (0-based) over `split` and returns its number of
  // batches. The engine has already set the pass's train/eval mode (and,
  // outside training, a no-grad guard). Training passes are shuffled per epoch; a pass's batches depend
  // only on (split, epoch), so (epoch, step) is the whole loader position
  // and a resumed run sees the same batches.
  virtual absl::StatusOr<int64_t> BeginPass(Split split, int epoch) = 0;

  // Loss (and accuracy counts) on the pass's next batch. The engine has set
  // train/eval mode and, outside training, a no-grad guard.
  virtual absl::StatusOr<BatchOutput> NextBatch() = 0;

  // Called once the stage has finished, with its best weights loaded, the
  // model in eval mode and a no-grad guard: writes into the run directory
  // what people would rather look at than read, e.g. reconstruction strips
  // (run_dir + "/samples/reconstructions/ae.png") or the class counts of the
  // splits (run_dir + "/splits.json").
  virtual absl::Status WriteArtifacts(const std::string& run_dir) {
    (void)run_dir;
    return absl::OkStatus();
  }

  // Health checks of the finished stage (HealthCheck), called after
  // WriteArtifacts in the same state. `best` is the metrics row of the
  // chosen epoch (val_loss, val_accuracy, val_<term> of NextBatch's terms).
  virtual absl::StatusOr<std::vector<HealthCheck>> Health(const Json& best) {
    (void)best;
    return std::vector<HealthCheck>{};
  }
};

// What a stage is built from. The engine seeds torch's global generator with
// the stage's init seed before calling the factory, so initial weights are a
// function of the run seed alone.
struct StageContext {
  const RunSpec* run = nullptr;
  const StageSpec* stage = nullptr;
  c10::Device device = c10::Device(c10::DeviceType::CPU);
  SeedTree* seeds = nullptr;  // the run's seed tree: streams a stage derives are logged in run.json
  uint64_t shuffle_seed = 0;  // this stage's "stage/<name>/shuffle" stream
};

// Builds a stage: opens and checks its data (a missing or corrupt dataset is
// an error here, before the run directory exists) and builds its model.
using StageFactory = std::function<absl::StatusOr<std::unique_ptr<Stage>>(const StageContext&)>;

struct StageKind {
  std::string name;  // e.g. "ae_pretrain"
  Json defaults;     // MakeStageDefaults(...): the kind's batch size, LR, options
  StageFactory create;
};

class StageRegistry {
 public:
  // Fails on a duplicate name.
  absl::Status Add(StageKind kind);
  const StageKind* Find(const std::string& name) const;
  std::vector<std::string> Names() const;
  // For ParseRunSpec.
  StageDefaultsLookup DefaultsLookup() const;

 private:
  std::map<std::string, StageKind> kinds_;
};

// The batches of one pass over `n` examples for stages that index their
// data: in order, or (shuffle) in a Fisher-Yates permutation drawn from
// DeriveSeed(shuffle_seed, "epoch_<epoch>"). A shuffled (training) pass
// drops a last batch of one example: batch norm needs two.
std::vector<std::vector<int64_t>> IndexBatches(int64_t n, int batch_size, bool shuffle, uint64_t shuffle_seed,
                                               int epoch);

// Every tensor (parameters and buffers) of `module`, by name.
TensorDict ModuleState(torch::nn::Module& module);

// Copies each tensor "x" of `state` into "<prefix>x" of `module` (shape and
// dtype must match). Every tensor of `state` must find its place; errors name
// the key and `what` (e.g. the earlier stage).
absl::Status LoadModuleState(torch::nn::Module& module, const TensorDict& state, const std::string& prefix,
                             const std::string& what);
// The same checks without copying anything.
absl::Status CheckModuleState(torch::nn::Module& module, const TensorDict& state, const std::string& prefix,
                              const std::string& what);

}  // namespace carnet::train

#endif  // CARNET_TRAIN_STAGE_H_
