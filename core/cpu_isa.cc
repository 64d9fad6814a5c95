#include "core/cpu_isa.h"

#include <cstdio>
#include <cstdlib>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"

namespace carnet {

absl::StatusOr<CpuIsa> ParseCpuIsa(const std::string& name) {
  const std::string n = absl::AsciiStrToUpper(name);
  if (n == "SSE41") return CpuIsa::kSse41;
  if (n == "AVX") return CpuIsa::kAvx;
  if (n == "AVX2") return CpuIsa::kAvx2;
  if (n == "AVX512_CORE" || n == "ALL") return CpuIsa::kAvx512Core;
  return absl::InvalidArgumentError(
      absl::StrCat("CARNET_MAX_CPU_ISA: unknown instruction set \"", name, "\" (SSE41, AVX, AVX2, AVX512_CORE, ALL)"));
}

CpuIsa DetectedCpuIsa() {
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
      __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512dq")) {
    return CpuIsa::kAvx512Core;
  }
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return CpuIsa::kAvx2;
  if (__builtin_cpu_supports("avx")) return CpuIsa::kAvx;
  return CpuIsa::kSse41;  // the build's baseline (-march=x86-64-v2)
}

absl::StatusOr<CpuIsa> EffectiveCpuIsa(const char* cap) {
  const CpuIsa detected = DetectedCpuIsa();
  if (cap == nullptr || *cap == '\0') return detected;
  absl::StatusOr<CpuIsa> limit = ParseCpuIsa(cap);
  if (!limit.ok()) return limit.status();
  return *limit < detected ? *limit : detected;
}

CpuIsa MaxCpuIsa() {
  static const CpuIsa isa = [] {
    absl::StatusOr<CpuIsa> effective = EffectiveCpuIsa(std::getenv("CARNET_MAX_CPU_ISA"));
    if (!effective.ok()) {
      std::fprintf(stderr, "%s\n", std::string(effective.status().message()).c_str());
      std::exit(2);
    }
    return *effective;
  }();
  return isa;
}

KernelVariant BestKernelVariant() {
  const CpuIsa isa = MaxCpuIsa();
  if (isa >= CpuIsa::kAvx512Core) return KernelVariant::kAvx512;
  return isa >= CpuIsa::kAvx2 ? KernelVariant::kAvx2 : KernelVariant::kGeneric;
}

std::vector<KernelVariant> RunnableKernelVariants() {
  std::vector<KernelVariant> variants;
  for (KernelVariant v : {KernelVariant::kGeneric, KernelVariant::kAvx2, KernelVariant::kAvx512}) {
    if (v <= BestKernelVariant()) variants.push_back(v);
  }
  return variants;
}

const char* KernelVariantName(KernelVariant variant) {
  switch (variant) {
    case KernelVariant::kGeneric: return "generic";
    case KernelVariant::kAvx2: return "avx2";
    case KernelVariant::kAvx512: return "avx512";
  }
  return "?";
}

const char* CpuIsaName(CpuIsa isa) {
  switch (isa) {
    case CpuIsa::kSse41: return "SSE41";
    case CpuIsa::kAvx: return "AVX";
    case CpuIsa::kAvx2: return "AVX2";
    case CpuIsa::kAvx512Core: return "AVX512_CORE";
  }
  return "?";
}

}  // namespace carnet
