// The one training loop every stage runs through (SPEC 3).
//
// Per stage: Adam with weight decay over the parameters that are not frozen;
// after `patience_lr` epochs without a better validation metric the LR is
// multiplied by `lr_factor` (and, as in the reference code, Adam is created
// afresh unless `recreate_on_plateau` is false); after `patience_es` such
// epochs the stage stops. The best epoch by the stage's validation metric
// (loss, or accuracy for classifiers) is kept, its test metrics are reported
// and its weights are what later stages warm-start from (`init_from`).
//
// Checkpoints: after every epoch checkpoints/<i>_<stage>.last.pt holds the
// model, the best epoch's weights, Adam, the schedule, torch's RNG state, the
// loader position and the metric rows, written atomically; a finished stage
// leaves checkpoints/<i>_<stage>.final.pt. A run killed anywhere, even inside
// a checkpoint write, continues from its last checkpoint when started again
// with the same spec, and ends with a result.json bitwise equal to an
// uninterrupted run's (CPU, same thread count). A run whose result.json
// exists is not run again.
//
// Shared stages (EngineOptions::stage_store): a stage whose key (its
// resolved spec and everything before it, train/stage_store.h) is stored is
// not trained again; its final.pt is hard-linked into the run and its
// artifacts copied, so the run reads and reports exactly as if it had
// trained it. A stage not stored yet trains in the store under a lock, so
// two runs needing it train it once and a killed trainer's checkpoint is
// resumed by whichever run takes the lock next.
//
// Stopping on request (EngineOptions::stop, set from a SIGTERM handler by
// //train:run): the engine finishes the optimiser step it is in and returns
// Cancelled; the checkpoint on disk is the last finished epoch's (written
// atomically at every epoch end), so the run started again resumes from it
// exactly, as after a kill, losing at most the epoch that was under way.
#ifndef CARNET_TRAIN_ENGINE_H_
#define CARNET_TRAIN_ENGINE_H_

#include <atomic>
#include <functional>
#include <string>

#include "absl/status/statusor.h"
#include "train/spec.h"
#include "train/stage.h"

namespace carnet::train {

struct EngineOptions {
  std::string out_dir;  // the run directory is <out_dir>/<spec.RunName()>
  // For tests: called at named points so a test can kill the process there:
  //   "step:<stage>:<epoch>:<step>"   after an optimiser step (1-based)
  //   "checkpoint:<stage>:<epoch>"    half-way through writing a checkpoint
  //   "epoch_end:<stage>:<epoch>"     after the checkpoint and metrics
  //   "final:<stage>"                 half-way through writing final.pt
  //   "result"                        just before result.json is written
  std::function<void(const std::string& point)> fault_hook;
  // When set and true: stop at the next step boundary with Cancelled.
  const std::atomic<bool>* stop = nullptr;
  // Empty: every stage trains in the run directory. Else the shared stage
  // store (train/stage_store.h): a stage whose key is stored there is reused,
  // one that is not is trained there (under its lock) for every later run.
  std::string stage_store;
};

struct RunOutcome {
  std::string run_dir;
  bool already_finished = false;  // result.json was there: nothing was trained
  Json result;                    // the contents of result.json
};

// Runs (or resumes, or just reads back) the run `spec`. Everything that can
// be checked before training (device, stage kinds, datasets, warm-start
// shapes) is checked before the run directory is created, so a bad spec
// leaves nothing behind. NaN or Inf in a loss or gradient stops the run with
// an error naming stage, epoch and step; the last good checkpoint stays.
absl::StatusOr<RunOutcome> RunTraining(const RunSpec& spec, const StageRegistry& registry,
                                       const EngineOptions& options);

// The best-epoch weights of stage `stage_name` of a run whose stage has
// finished (its final.pt), on the CPU: how experiments load a trained model.
absl::StatusOr<TensorDict> LoadFinishedStageWeights(const std::string& run_dir, const std::string& stage_name);

}  // namespace carnet::train

#endif  // CARNET_TRAIN_ENGINE_H_
