#include "core/pt_file.h"

#include <torch/serialize.h>
#include <torch/torch.h>

#include "absl/strings/str_cat.h"
#include "core/atomic_file.h"
#include "core/status_macros.h"

namespace carnet {

absl::StatusOr<TensorDict> LoadTensorDict(const std::string& path) {
  ASSIGN_OR_RETURN(std::string bytes, ReadFile(path));
  c10::IValue value;
  try {
    value = torch::pickle_load(std::vector<char>(bytes.begin(), bytes.end()));
  } catch (const std::exception& e) {
    return absl::DataLossError(
        absl::StrCat(path, ": not a readable torch.save file: ", e.what()));
  }
  if (!value.isGenericDict()) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": expected a dict at the top level, found ", value.tagKind()));
  }
  TensorDict out;
  for (const auto& entry : value.toGenericDict()) {
    if (!entry.key().isString()) {
      return absl::InvalidArgumentError(absl::StrCat(path, ": a key is not a string"));
    }
    const std::string key = entry.key().toStringRef();
    const c10::IValue& v = entry.value();
    if (v.isTensor()) {
      out[key] = v.toTensor();
    } else if (v.isInt()) {
      out[key] = torch::tensor(v.toInt(), torch::kInt64);
    } else if (v.isDouble()) {
      out[key] = torch::tensor(v.toDouble(), torch::kFloat64);
    } else if (v.isBool()) {
      out[key] = torch::tensor(v.toBool(), torch::kBool);
    } else {
      return absl::InvalidArgumentError(
          absl::StrCat(path, ": key '", key, "' holds a ", v.tagKind(), ", not a tensor or number"));
    }
  }
  return out;
}

absl::Status SaveTensorDict(const std::string& path, const TensorDict& dict) {
  c10::impl::GenericDict generic(c10::StringType::get(), c10::TensorType::get());
  for (const auto& [key, tensor] : dict) generic.insert(key, tensor);
  std::vector<char> bytes;
  try {
    bytes = torch::pickle_save(c10::IValue(generic));
  } catch (const std::exception& e) {
    return absl::InternalError(absl::StrCat(path, ": cannot serialise: ", e.what()));
  }
  return WriteFileAtomically(path, std::string_view(bytes.data(), bytes.size()));
}

absl::StatusOr<at::Tensor> GetTensor(const TensorDict& dict, const std::string& key,
                                     const std::string& what) {
  auto it = dict.find(key);
  if (it == dict.end()) return absl::NotFoundError(absl::StrCat(what, ": no key '", key, "'"));
  return it->second;
}

}  // namespace carnet
