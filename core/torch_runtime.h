// Process-wide LibTorch settings that decide reproducibility: the seed of
// torch's global generator and the thread count. Kept out of <torch/torch.h>
// so that callers compile fast.
#ifndef CARNET_CORE_TORCH_RUNTIME_H_
#define CARNET_CORE_TORCH_RUNTIME_H_

#include <cstdint>
#include <string>

namespace carnet {

// Seeds torch's global CPU (and, where present, CUDA) generator.
void SeedTorch(uint64_t seed);

// Fixes intra-op threads (OpenMP/oneDNN) to `threads` (>= 1). Inter-op
// threads are set to 1 the first time (LibTorch allows that only once).
// Same seed + same thread count => bitwise the same results on CPU.
void SetTorchThreads(int threads);
int TorchThreads();

// "libtorch 1.13.1, mujoco 2.2.2, opencv 4.6.0" style versions of the
// linked libraries, for run records.
std::string TorchVersion();

// True when the linked LibTorch can use a CUDA device right now.
bool CudaAvailable();

}  // namespace carnet

#endif  // CARNET_CORE_TORCH_RUNTIME_H_
