#include "core/torch_runtime.h"

#include <ATen/Parallel.h>
#include <torch/cuda.h>
#include <torch/torch.h>
#include <torch/version.h>

#include <mutex>

namespace carnet {

void SeedTorch(uint64_t seed) { torch::manual_seed(seed); }

void SetTorchThreads(int threads) {
  static std::once_flag interop_once;
  std::call_once(interop_once, [] {
    try {
      at::set_num_interop_threads(1);
    } catch (const std::exception&) {
      // Already fixed by an earlier parallel call: nothing to do.
    }
  });
  at::set_num_threads(threads < 1 ? 1 : threads);
}

int TorchThreads() { return at::get_num_threads(); }

std::string TorchVersion() { return TORCH_VERSION; }

bool CudaAvailable() { return torch::cuda::is_available(); }

}  // namespace carnet
