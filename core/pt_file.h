// Reading and writing dictionaries of tensors in PyTorch's `torch.save` zip
// format: the golden fixtures and reference state dicts are such files.
#ifndef CARNET_CORE_PT_FILE_H_
#define CARNET_CORE_PT_FILE_H_

#include <map>
#include <string>

#include <ATen/core/Tensor.h>

#include "absl/status/statusor.h"

namespace carnet {

// Keys in sorted order, so iteration is deterministic.
using TensorDict = std::map<std::string, at::Tensor>;

// Loads a dict saved by `torch.save({...}, path)`. Tensor values are kept as
// they are; Python ints, floats and bools become 0-d tensors (int64, double,
// bool), so a fixture's `num_params` is `dict.at("num_params").item<int64_t>()`.
// Errors name the file: missing, unreadable, not a dict, or a value of
// another type (naming the key).
absl::StatusOr<TensorDict> LoadTensorDict(const std::string& path);

// Writes `dict` in the same format (readable by Python's torch.load),
// atomically: a reader never sees a half-written file.
absl::Status SaveTensorDict(const std::string& path, const TensorDict& dict);

// The value at `key`, or NotFound naming the key and `what` (e.g. the file).
absl::StatusOr<at::Tensor> GetTensor(const TensorDict& dict, const std::string& key,
                                     const std::string& what);

}  // namespace carnet

#endif  // CARNET_CORE_PT_FILE_H_
