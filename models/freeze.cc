#include "models/freeze.h"

#include <torch/nn.h>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace carnet::models {

void Freeze(torch::nn::Module& module) {
  for (at::Tensor& p : module.parameters()) p.requires_grad_(false);
  module.eval();
}

absl::Status FreezePrefixes(torch::nn::Module& root, const std::vector<std::string>& prefixes) {
  const auto named = root.named_modules(/*name_prefix=*/"", /*include_self=*/false);
  std::vector<std::shared_ptr<torch::nn::Module>> targets;
  for (const std::string& prefix : prefixes) {
    const std::string name = !prefix.empty() && prefix.back() == '.' ? prefix.substr(0, prefix.size() - 1) : prefix;
    const auto* found = named.find(name);
    if (found == nullptr) {
      std::vector<std::string> children;
      for (const auto& item : root.named_children()) children.push_back(item.key());
      return absl::InvalidArgumentError(absl::StrCat("FreezePrefixes: prefix '", prefix, "' names no submodule of ",
                                                     root.name(), " (children: ", absl::StrJoin(children, ", "),
                                                     ")"));
    }
    targets.push_back(*found);
  }
  for (const auto& target : targets) Freeze(*target);
  return absl::OkStatus();
}

absl::Status CheckFrozen(const torch::nn::Module& module, const std::string& what) {
  if (module.is_training()) return absl::FailedPreconditionError(absl::StrCat(what, " must be frozen but is in training mode"));
  for (const auto& child : module.named_modules("", /*include_self=*/false)) {
    if (child.value()->is_training()) {
      return absl::FailedPreconditionError(
          absl::StrCat(what, " must be frozen but its submodule '", child.key(), "' is in training mode"));
    }
  }
  for (const auto& p : module.named_parameters()) {
    if (p.value().requires_grad()) {
      return absl::FailedPreconditionError(
          absl::StrCat(what, " must be frozen but its parameter '", p.key(), "' requires grad"));
    }
  }
  return absl::OkStatus();
}

bool IsFrozen(const torch::nn::Module& module) { return CheckFrozen(module, "module").ok(); }

std::vector<at::Tensor> TrainableParameters(const torch::nn::Module& module) {
  std::vector<at::Tensor> out;
  for (const at::Tensor& p : module.parameters()) {
    if (p.requires_grad()) out.push_back(p);
  }
  return out;
}

bool UnderPrefix(const std::string& name, const std::vector<std::string>& prefixes) {
  for (const std::string& p : prefixes) {
    if (name.rfind(p, 0) == 0 || (name + ".").rfind(p, 0) == 0) return true;
  }
  return false;
}

std::vector<at::Tensor> FreezeParametersUnder(torch::nn::Module& root, const std::vector<std::string>& prefixes) {
  std::vector<at::Tensor> trainable;
  for (auto& p : root.named_parameters(/*recurse=*/true)) {
    const bool frozen = UnderPrefix(p.key(), prefixes);
    p.value().set_requires_grad(!frozen);
    if (!frozen) trainable.push_back(p.value());
  }
  return trainable;
}

void TrainExceptUnder(torch::nn::Module& root, const std::vector<std::string>& prefixes) {
  root.train(true);
  for (auto& m : root.named_modules("", /*include_self=*/false)) {
    if (UnderPrefix(m.key(), prefixes)) m.value()->eval();
  }
}

}  // namespace carnet::models
