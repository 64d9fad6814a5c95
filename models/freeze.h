// "Frozen" made concrete for sequential training (World Models trains the
// VAE, then the MDN-RNN on the frozen VAE, then the controller on both;
// CARNet's stages freeze the autoencoder; the training engine freezes a
// stage's frozen_prefixes; DQN freezes its backbone): a
// frozen module has no parameter that requires grad (so it gets no gradient
// and belongs in no optimiser) and is in eval mode (so BatchNorm running
// statistics and dropout stay put). Both are needed: requires_grad alone
// still lets BN statistics drift in train mode.
#ifndef CARNET_MODELS_FREEZE_H_
#define CARNET_MODELS_FREEZE_H_

#include <string>
#include <vector>

#include <ATen/core/Tensor.h>
#include <torch/nn/module.h>

#include "absl/status/status.h"

namespace carnet::models {

// requires_grad false on every parameter, eval mode on every submodule.
void Freeze(torch::nn::Module& module);

// Freezes the submodules of `root` named by `prefixes` ("vae." freezes the
// submodule "vae"; nested names like "vae.autoencoder." work too).
// InvalidArgument naming the prefix when one names no submodule; nothing is
// changed then.
absl::Status FreezePrefixes(torch::nn::Module& root, const std::vector<std::string>& prefixes);

// Frozen as defined above: no parameter requires grad and no submodule
// (itself included) is in training mode.
bool IsFrozen(const torch::nn::Module& module);

// OK when IsFrozen(module); else FailedPrecondition naming `what` and why
// (training mode or a trainable parameter, by name).
absl::Status CheckFrozen(const torch::nn::Module& module, const std::string& what);

// The parameters that require grad: what an optimiser should get.
std::vector<at::Tensor> TrainableParameters(const torch::nn::Module& module);

// A parameter or submodule name under one of `prefixes`: it starts with one,
// or does with a "." appended ("encoder" is under "encoder.").
bool UnderPrefix(const std::string& name, const std::vector<std::string>& prefixes);

// For a training loop that switches modes every epoch (train/engine.cc):
// requires_grad false on the parameters under `prefixes`, true on the
// others; returns the others, for the optimiser.
std::vector<at::Tensor> FreezeParametersUnder(torch::nn::Module& root, const std::vector<std::string>& prefixes);
// Train mode, but the submodules under `prefixes` stay in eval mode.
void TrainExceptUnder(torch::nn::Module& root, const std::vector<std::string>& prefixes);

}  // namespace carnet::models

#endif  // CARNET_MODELS_FREEZE_H_
