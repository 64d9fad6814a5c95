// Floating-point operations of the convolutional autoencoder, counted from
// its architecture (a multiply-add is 2): what the training step's achieved
// GFLOP/s (//benchmarks:train_step) is measured against. Convolutions,
// transposed convolutions and the attention stem's projections are counted;
// batch norm and ReLU (a few operations per element) are not.
#ifndef CARNET_MODELS_FLOPS_H_
#define CARNET_MODELS_FLOPS_H_

#include <cstdint>

#include "models/architecture.h"

namespace carnet::models {

struct AutoencoderFlops {
  int64_t encoder = 0;  // one image through pre + enc, forward
  int64_t decoder = 0;  // one latent through dec, forward
};

AutoencoderFlops ForwardFlops(const Architecture& arch);

// One CARNet joint training step per window of `frames` frames: encode
// every frame, the recurrent cell over frames - 1 steps (GRU: 3 gates, LSTM:
// 4), decode frames + (frames - 1) images; backward counted as twice the
// forward (the gradients of inputs and of weights).
int64_t JointStepFlopsPerWindow(const Architecture& arch, int frames, bool lstm);

}  // namespace carnet::models

#endif  // CARNET_MODELS_FLOPS_H_
