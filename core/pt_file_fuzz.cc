// Fuzz target: the tensor-dict .pt loader (core/pt_file.h), LibTorch's
// pickle_load and our checks around it. Input member: "file.pt". Seeds:
// dicts written by SaveTensorDict (float, int64 and bool tensors of several
// shapes, a scalar, an empty tensor).
#include <torch/torch.h>

#include "absl/strings/str_cat.h"
#include "core/atomic_file.h"
#include "core/fuzz_target.h"
#include "core/pt_file.h"

namespace carnet {
namespace {

absl::Status Run(const fuzz::Bundle& input, const std::string& scratch) {
  if (absl::Status st = fuzz::WriteBundle(input, scratch); !st.ok()) return st;
  absl::StatusOr<TensorDict> dict = LoadTensorDict(scratch + "/file.pt");
  if (!dict.ok()) return dict.status();
  for (const auto& [key, tensor] : *dict) {
    // Touch every element: a tensor whose storage is shorter than its shape
    // claims would read out of bounds here.
    if (tensor.defined() && tensor.numel() > 0) (void)tensor.to(torch::kFloat64).sum().item<double>();
  }
  return absl::OkStatus();
}

absl::StatusOr<std::vector<fuzz::Bundle>> Seeds(const std::string& scratch) {
  torch::manual_seed(1);
  const std::vector<TensorDict> dicts = {
      {{"weight", torch::randn({3, 4})}, {"bias", torch::zeros({4})}, {"steps", torch::tensor(7, torch::kInt64)}},
      {{"mask", torch::ones({2, 2}, torch::kBool)},
       {"empty", torch::zeros({0, 3})},
       {"ids", torch::arange(10, torch::kInt64).reshape({2, 5})},
       {"strided", torch::randn({4, 6}).t()}},
  };
  std::vector<fuzz::Bundle> seeds;
  for (size_t i = 0; i < dicts.size(); ++i) {
    const std::string path = absl::StrCat(scratch, "/seed", i, ".pt");
    if (absl::Status st = MakeDirs(scratch); !st.ok()) return st;
    if (absl::Status st = SaveTensorDict(path, dicts[i]); !st.ok()) return st;
    absl::StatusOr<std::string> bytes = ReadFile(path);
    if (!bytes.ok()) return bytes.status();
    seeds.push_back({{"file.pt", *std::move(bytes)}});
  }
  return seeds;
}

}  // namespace
}  // namespace carnet

carnet::fuzz::Target MakeTarget() {
  torch::set_num_threads(1);
  return {carnet::Run, carnet::Seeds};
}

CARNET_FUZZ_TARGET(MakeTarget)
