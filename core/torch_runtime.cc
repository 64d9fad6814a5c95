#include "core/torch_runtime.h"

#include <ATen/Parallel.h>
#include <torch/cuda.h>
#include <torch/types.h>
#include <torch/utils.h>
#include <torch/cuda.h>
#include <torch/version.h>

#include <dlfcn.h>
#include <malloc.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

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

void KeepFreedTensorMemory() {
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
}

void ReexecWithPassiveOmpWait(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") != nullptr) return;
  setenv("OMP_WAIT_POLICY", "PASSIVE", /*overwrite=*/1);
  execv("/proc/self/exe", argv);
  std::fprintf(stderr, "ReexecWithPassiveOmpWait: exec /proc/self/exe failed (%s); OpenMP threads keep spinning\n",
               std::strerror(errno));
}

int TorchThreads() { return at::get_num_threads(); }

std::string TorchVersion() { return TORCH_VERSION; }

std::string BlasLibrary() {
  void* sgemm = dlsym(RTLD_DEFAULT, "sgemm_");
  Dl_info info;
  if (sgemm == nullptr || dladdr(sgemm, &info) == 0 || info.dli_fname == nullptr) return "builtin";
  char resolved[4096];
  return realpath(info.dli_fname, resolved) != nullptr ? resolved : info.dli_fname;
}

bool CudaAvailable() { return torch::cuda::is_available(); }

}  // namespace carnet
