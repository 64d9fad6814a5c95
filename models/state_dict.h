// Moving weights in and out of our modules: reference state dicts (the
// `param.<path>` keys of the golden fixtures, or a plain state dict saved by
// the authors' Python code) through an explicit name mapping, and our own
// checkpoints (core/pt_file.h format, our names).
#ifndef CARNET_MODELS_STATE_DICT_H_
#define CARNET_MODELS_STATE_DICT_H_

#include <cstdint>
#include <string>
#include <vector>

#include <torch/nn/module.h>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "core/pt_file.h"

namespace carnet::models {

// Rewrites a name that starts with `from` to start with `to`.
struct NameRule {
  std::string from;
  std::string to;
};

// Reference path -> our path. Our modules mirror the reference tree
// (autoencoder.encoder.<i>, rnn.weight_ih_l0, backbone.*, imitation.fc.<i>),
// so the only rewrite is the attention stem: attention_conv.<i> -> pre.<i>,
// also under a prefix (autoencoder.attention_conv.* etc.).
const std::vector<NameRule>& ReferenceNameRules();

// `name` with the first matching rule applied (rules match at the start or
// after a '.'); unchanged when none matches.
std::string MapName(const std::string& name, const std::vector<NameRule>& rules);

// The entries of `dict` whose keys start with `prefix`, with it stripped:
// Fixture params are SubDict(fixture, "param."); the AE of a CARNet file is
// SubDict(state, "autoencoder.").
TensorDict SubDict(const TensorDict& dict, const std::string& prefix);

// Our module's parameters and buffers by our names (tensors shared, not copied).
TensorDict ModuleStateDict(const torch::nn::Module& module);

// Copies every entry of `state` (names mapped with `rules`) into the module's
// parameters and buffers. All or nothing: InvalidArgument, naming `origin`,
// listing missing keys (module entries not in `state`), unexpected keys
// (entries the module has not) and shape mismatches, before anything is copied.
absl::Status LoadStateDict(torch::nn::Module& module, const TensorDict& state,
                           const std::vector<NameRule>& rules, absl::string_view origin);

// A reference .pt file: a fixture (its `param.` entries) or a plain state
// dict, mapped with ReferenceNameRules(); `prefix` selects a subtree first
// (e.g. "autoencoder." to load a CARNet file's AE into an Autoencoder).
absl::Status LoadReferenceFile(torch::nn::Module& module, const std::string& path,
                               const std::string& prefix = "");

// Our own checkpoints: the module's state dict under our names, written
// atomically; loading checks names and shapes like LoadStateDict.
absl::Status SaveCheckpoint(const torch::nn::Module& module, const std::string& path);
absl::Status LoadCheckpoint(torch::nn::Module& module, const std::string& path);

// Number of parameter elements (BN running statistics are buffers, not
// counted); with trainable_only, only those with requires_grad.
int64_t CountParameters(const torch::nn::Module& module, bool trainable_only = true);

}  // namespace carnet::models

#endif  // CARNET_MODELS_STATE_DICT_H_
