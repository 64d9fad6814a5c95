#include "models/state_dict.h"

#include <torch/nn.h>
#include <torch/utils.h>

#include <set>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "core/status_macros.h"

namespace carnet::models {
namespace {

std::string ShapeString(const at::Tensor& t) { return absl::StrCat("(", absl::StrJoin(t.sizes(), ","), ")"); }

// At most `limit` names, then a count: errors stay readable for a whole tree.
std::string NameList(const std::vector<std::string>& names, size_t limit = 12) {
  std::vector<std::string> head(names.begin(), names.begin() + std::min(limit, names.size()));
  std::string out = absl::StrJoin(head, ", ");
  if (names.size() > limit) absl::StrAppend(&out, ", ... (", names.size() - limit, " more)");
  return out;
}

}  // namespace

const std::vector<NameRule>& ReferenceNameRules() {
  static const auto* rules = new std::vector<NameRule>{{"attention_conv.", "pre."}};
  return *rules;
}

std::string MapName(const std::string& name, const std::vector<NameRule>& rules) {
  for (const NameRule& rule : rules) {
    if (absl::StartsWith(name, rule.from)) return rule.to + name.substr(rule.from.size());
    const size_t at = name.find("." + rule.from);
    if (at != std::string::npos) {
      return name.substr(0, at + 1) + rule.to + name.substr(at + 1 + rule.from.size());
    }
  }
  return name;
}

TensorDict SubDict(const TensorDict& dict, const std::string& prefix) {
  TensorDict out;
  for (const auto& [key, value] : dict) {
    if (absl::StartsWith(key, prefix)) out[key.substr(prefix.size())] = value;
  }
  return out;
}

TensorDict ModuleStateDict(const torch::nn::Module& module) {
  TensorDict out;
  for (const auto& item : module.named_parameters(/*recurse=*/true)) out[item.key()] = item.value();
  for (const auto& item : module.named_buffers(/*recurse=*/true)) out[item.key()] = item.value();
  return out;
}

absl::Status LoadStateDict(torch::nn::Module& module, const TensorDict& state, const std::vector<NameRule>& rules,
                           absl::string_view origin) {
  TensorDict ours = ModuleStateDict(module);
  TensorDict mapped;
  std::vector<std::string> unexpected, mismatched, missing;
  std::set<std::string> matched;  // our names that `state` provides, fitting or not
  for (const auto& [key, value] : state) {
    const std::string name = MapName(key, rules);
    auto it = ours.find(name);
    if (it == ours.end()) {
      unexpected.push_back(key == name ? key : absl::StrCat(key, " (as ", name, ")"));
      continue;
    }
    matched.insert(name);
    if (!it->second.sizes().equals(value.sizes())) {
      mismatched.push_back(absl::StrCat(key, " ", ShapeString(value), " vs ours ", ShapeString(it->second)));
    } else {
      mapped[name] = value;
    }
  }
  for (const auto& item : ours) {
    if (!matched.count(item.first)) missing.push_back(item.first);
  }
  if (!unexpected.empty() || !mismatched.empty() || !missing.empty()) {
    std::vector<std::string> parts;
    if (!missing.empty()) parts.push_back(absl::StrCat("missing keys: ", NameList(missing)));
    if (!unexpected.empty()) parts.push_back(absl::StrCat("unexpected keys: ", NameList(unexpected)));
    if (!mismatched.empty()) parts.push_back(absl::StrCat("shape mismatches: ", NameList(mismatched)));
    return absl::InvalidArgumentError(
        absl::StrCat(std::string(origin), ": state dict does not fit the module: ", absl::StrJoin(parts, "; ")));
  }
  torch::NoGradGuard no_grad;
  for (const auto& [name, value] : mapped) {
    at::Tensor target = ours.at(name);
    target.copy_(value.to(target.dtype()));
  }
  return absl::OkStatus();
}

absl::Status LoadReferenceFile(torch::nn::Module& module, const std::string& path, const std::string& prefix) {
  ASSIGN_OR_RETURN(TensorDict file, LoadTensorDict(path));
  TensorDict params = SubDict(file, "param.");
  if (params.empty()) params = file;  // a plain state dict
  if (!prefix.empty()) params = SubDict(params, prefix);
  return LoadStateDict(module, params, ReferenceNameRules(), prefix.empty() ? path : path + " [" + prefix + "]");
}

absl::Status SaveCheckpoint(const torch::nn::Module& module, const std::string& path) {
  TensorDict state;
  for (const auto& [name, tensor] : ModuleStateDict(module)) state[name] = tensor.detach().cpu().contiguous();
  return SaveTensorDict(path, state);
}

absl::Status LoadCheckpoint(torch::nn::Module& module, const std::string& path) {
  ASSIGN_OR_RETURN(TensorDict state, LoadTensorDict(path));
  return LoadStateDict(module, state, /*rules=*/{}, path);
}

int64_t CountParameters(const torch::nn::Module& module, bool trainable_only) {
  int64_t count = 0;
  for (const at::Tensor& p : module.parameters(/*recurse=*/true)) {
    if (!trainable_only || p.requires_grad()) count += p.numel();
  }
  return count;
}

}  // namespace carnet::models
