#include "train/stage.h"

#include <torch/nn.h>
#include <torch/utils.h>

#include "absl/strings/str_cat.h"
#include "core/seeding.h"

namespace carnet::train {

const char* SplitName(Split split) {
  switch (split) {
    case Split::kTrain: return "train";
    case Split::kValidation: return "validation";
    case Split::kTest: return "test";
  }
  return "?";
}

absl::Status StageRegistry::Add(StageKind kind) {
  const std::string name = kind.name;
  if (!kinds_.emplace(name, std::move(kind)).second) {
    return absl::AlreadyExistsError(absl::StrCat("stage kind \"", name, "\" is registered twice"));
  }
  return absl::OkStatus();
}

const StageKind* StageRegistry::Find(const std::string& name) const {
  const auto it = kinds_.find(name);
  return it == kinds_.end() ? nullptr : &it->second;
}

std::vector<std::string> StageRegistry::Names() const {
  std::vector<std::string> names;
  for (const auto& [name, kind] : kinds_) names.push_back(name);
  return names;
}

StageDefaultsLookup StageRegistry::DefaultsLookup() const {
  return [this](const std::string& kind) -> const Json* {
    const StageKind* k = Find(kind);
    return k == nullptr ? nullptr : &k->defaults;
  };
}

std::vector<std::vector<int64_t>> IndexBatches(int64_t n, int batch_size, bool shuffle, uint64_t shuffle_seed,
                                               int epoch) {
  std::vector<int64_t> order(n);
  for (int64_t i = 0; i < n; ++i) order[i] = i;
  if (shuffle) {
    std::mt19937_64 rng(DeriveSeed(shuffle_seed, absl::StrCat("epoch_", epoch)));
    for (int64_t i = n - 1; i > 0; --i) std::swap(order[i], order[rng() % static_cast<uint64_t>(i + 1)]);
  }
  std::vector<std::vector<int64_t>> batches;
  for (int64_t start = 0; start < n; start += batch_size) {
    const int64_t end = std::min(n, start + batch_size);
    if (shuffle && end - start < 2 && !batches.empty()) break;
    batches.emplace_back(order.begin() + start, order.begin() + end);
  }
  return batches;
}

TensorDict ModuleState(torch::nn::Module& module) {
  TensorDict state;
  for (const auto& p : module.named_parameters(/*recurse=*/true)) state[p.key()] = p.value();
  for (const auto& b : module.named_buffers(/*recurse=*/true)) state[b.key()] = b.value();
  return state;
}

namespace {

absl::Status MatchState(torch::nn::Module& module, const TensorDict& state, const std::string& prefix,
                        const std::string& what, bool copy) {
  TensorDict target = ModuleState(module);
  torch::NoGradGuard no_grad;
  for (const auto& [key, value] : state) {
    const std::string name = prefix + key;
    const auto it = target.find(name);
    if (it == target.end()) {
      return absl::NotFoundError(absl::StrCat(what, ": tensor \"", key, "\" has no place \"", name, "\" in the model"));
    }
    if (it->second.sizes() != value.sizes() || it->second.scalar_type() != value.scalar_type()) {
      return absl::InvalidArgumentError(absl::StrCat(what, ": tensor \"", key, "\" is ", value.toString(),
                                                     c10::str(value.sizes()), " but \"", name, "\" is ",
                                                     it->second.toString(), c10::str(it->second.sizes())));
    }
    if (copy) it->second.copy_(value);
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status LoadModuleState(torch::nn::Module& module, const TensorDict& state, const std::string& prefix,
                             const std::string& what) {
  return MatchState(module, state, prefix, what, /*copy=*/true);
}

absl::Status CheckModuleState(torch::nn::Module& module, const TensorDict& state, const std::string& prefix,
                              const std::string& what) {
  return MatchState(module, state, prefix, what, /*copy=*/false);
}

}  // namespace carnet::train
