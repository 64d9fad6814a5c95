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

// Keeps freed tensor memory in the process (glibc mallopt: no mmap below
// 32 MiB, no trimming) so that the next step's tensors do not page-fault
// fresh pages in; on this VM those faults were a large part of a training
// step. Call once at startup, before the big allocations.
void KeepFreedTensorMemory();

// OpenMP's idle threads spin by default, burning the time that the other
// torch thread, the data loader or a neighbour's compiler needs on a shared
// 2-core machine (a training step here took 3x the CPU time with spinning).
// libgomp reads OMP_WAIT_POLICY once, before main, so this re-executes the
// program (same arguments) with OMP_WAIT_POLICY=PASSIVE unless the variable
// is already set; a failed exec is reported and the program goes on. Call
// first thing in main.
void ReexecWithPassiveOmpWait(char** argv);

// "libtorch 1.13.1, mujoco 2.2.2, opencv 4.6.0" style versions of the
// linked libraries, for run records.
std::string TorchVersion();

// The shared library that LibTorch's BLAS calls (sgemm_) bind to, e.g.
// "/usr/lib/x86_64-linux-gnu/openblas-openmp/libopenblas.so.0", for run
// records: it decides the float32 results of every Linear, GRU and LSTM.
// "builtin" when no separate BLAS library provides sgemm_ (MKL linked in).
std::string BlasLibrary();

// True when the linked LibTorch can use a CUDA device right now.
bool CudaAvailable();

}  // namespace carnet

#endif  // CARNET_CORE_TORCH_RUNTIME_H_
