// Toy stages for testing the engine on its own: a small MLP (Linear, BN,
// tanh, Linear) fitting synthetic data drawn from the run's data seed, or a
// dataset file (a torch.save dict with "x" (N,inputs) float and "y": (N,1)
// float targets or (N) int64 classes). "toy_regression" minimises MSE;
// "toy_classification" is selected by validation accuracy, like imitation.
// Options: examples, inputs, hidden, classes, noise, frozen (name prefixes,
// e.g. ["l1."]), and poison/poison_after_batches ("loss" or "grad": make the
// loss or a gradient NaN after that many training batches, to test the guard).
#ifndef CARNET_TRAIN_TOY_STAGE_H_
#define CARNET_TRAIN_TOY_STAGE_H_

#include "absl/status/status.h"
#include "train/stage.h"

namespace carnet::train {

absl::Status RegisterToyStages(StageRegistry& registry);

}  // namespace carnet::train

#endif  // CARNET_TRAIN_TOY_STAGE_H_
