// The health checks the stages share (train/stage.h HealthCheck): what a
// degenerate solution of a reconstruction or a classification looks like.
#ifndef CARNET_TRAIN_HEALTH_H_
#define CARNET_TRAIN_HEALTH_H_

#include <vector>

#include <ATen/core/Tensor.h>

#include "train/stage.h"

namespace carnet::train {

// std over images of `reconstructions` / std over images of `inputs`, each
// averaged over pixels; both (N, C, H, W) with N >= 2. 0 for a decoder that
// draws the same image for every input, about 1 for one that follows them.
double ReconstructionSpread(const at::Tensor& reconstructions, const at::Tensor& inputs);

// An imitation head against answering the majority class always: validation
// accuracy minus the validation split's majority-class rate, in points, at
// least 1. Reads val_accuracy and val_majority_rate of the chosen epoch's
// row; none when the row has no majority rate (features not cached).
std::vector<HealthCheck> ClassifierHealth(const Json& best);

}  // namespace carnet::train

#endif  // CARNET_TRAIN_HEALTH_H_
