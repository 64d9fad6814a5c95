// Which instruction sets the project's own kernels may use. The CPU decides
// what can run; CARNET_MAX_CPU_ISA (named as oneDNN's ONEDNN_MAX_CPU_ISA is:
// SSE41, AVX, AVX2, AVX512_CORE, ALL) caps it, so that one machine can run
// the tests as a machine with a lower instruction set would (ci/isa_caps).
// LibTorch's own dispatch has its own caps: ATEN_CPU_CAPABILITY for ATen's
// vectorised kernels and ONEDNN_MAX_CPU_ISA for oneDNN; ci/isa_caps sets
// all three together.
#ifndef CARNET_CORE_CPU_ISA_H_
#define CARNET_CORE_CPU_ISA_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace carnet {

// Ordered: each level implies the ones below.
enum class CpuIsa { kSse41 = 0, kAvx = 1, kAvx2 = 2, kAvx512Core = 3 };

// "SSE41" -> kSse41, ... ("ALL" is the highest); case-insensitive.
// InvalidArgument naming the value and the accepted names otherwise.
absl::StatusOr<CpuIsa> ParseCpuIsa(const std::string& name);

// The highest level this CPU supports.
CpuIsa DetectedCpuIsa();

// The detected level, lowered to `cap` (nullptr or "" for none).
absl::StatusOr<CpuIsa> EffectiveCpuIsa(const char* cap);

// EffectiveCpuIsa(getenv("CARNET_MAX_CPU_ISA")), computed once. A value that
// does not parse ends the process with a message naming it (exit status 2):
// a typo must not silently test the default dispatch.
CpuIsa MaxCpuIsa();

const char* CpuIsaName(CpuIsa isa);

// The variants the project's own kernels are compiled in (the MS-SSIM and
// batch-norm loops: the build's baseline, and AVX2 and AVX-512 by target
// pragmas), and the best one MaxCpuIsa() allows. Ordered as CpuIsa.
enum class KernelVariant { kGeneric, kAvx2, kAvx512 };
KernelVariant BestKernelVariant();

// Every variant this process may run (MaxCpuIsa()), the baseline first.
std::vector<KernelVariant> RunnableKernelVariants();

const char* KernelVariantName(KernelVariant variant);  // "generic", "avx2", "avx512"

}  // namespace carnet

#endif  // CARNET_CORE_CPU_ISA_H_
