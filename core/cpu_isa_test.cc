#include "core/cpu_isa.h"

#include "gtest/gtest.h"

namespace carnet {
namespace {

TEST(CpuIsa, ParsesOneDnnNames) {
  EXPECT_EQ(*ParseCpuIsa("SSE41"), CpuIsa::kSse41);
  EXPECT_EQ(*ParseCpuIsa("avx"), CpuIsa::kAvx);
  EXPECT_EQ(*ParseCpuIsa("AVX2"), CpuIsa::kAvx2);
  EXPECT_EQ(*ParseCpuIsa("AVX512_CORE"), CpuIsa::kAvx512Core);
  EXPECT_EQ(*ParseCpuIsa("ALL"), CpuIsa::kAvx512Core);
  const absl::StatusOr<CpuIsa> bad = ParseCpuIsa("AVX3");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("\"AVX3\""), absl::string_view::npos) << bad.status();
  EXPECT_NE(bad.status().message().find("CARNET_MAX_CPU_ISA"), absl::string_view::npos) << bad.status();
}

TEST(CpuIsa, CapLowersButNeverRaisesTheDetectedLevel) {
  const CpuIsa detected = DetectedCpuIsa();
  EXPECT_EQ(*EffectiveCpuIsa(nullptr), detected);
  EXPECT_EQ(*EffectiveCpuIsa(""), detected);
  EXPECT_EQ(*EffectiveCpuIsa("ALL"), detected);
  EXPECT_EQ(*EffectiveCpuIsa("SSE41"), CpuIsa::kSse41);
  EXPECT_LE(*EffectiveCpuIsa("AVX2"), CpuIsa::kAvx2);
  EXPECT_LE(*EffectiveCpuIsa("AVX2"), detected);
  EXPECT_FALSE(EffectiveCpuIsa("sse2").ok());
}

TEST(CpuIsa, NamesRoundTrip) {
  for (CpuIsa isa : {CpuIsa::kSse41, CpuIsa::kAvx, CpuIsa::kAvx2, CpuIsa::kAvx512Core}) {
    EXPECT_EQ(*ParseCpuIsa(CpuIsaName(isa)), isa);
  }
}

TEST(CpuIsa, TheKernelVariantFollowsTheCappedLevel) {
  const CpuIsa isa = MaxCpuIsa();
  const KernelVariant best = BestKernelVariant();
  EXPECT_EQ(best, isa >= CpuIsa::kAvx512Core ? KernelVariant::kAvx512
                  : isa >= CpuIsa::kAvx2     ? KernelVariant::kAvx2
                                             : KernelVariant::kGeneric)
      << CpuIsaName(isa);
  const std::vector<KernelVariant> runnable = RunnableKernelVariants();
  ASSERT_FALSE(runnable.empty());
  EXPECT_EQ(runnable.front(), KernelVariant::kGeneric);
  EXPECT_EQ(runnable.back(), best);
  EXPECT_STREQ(KernelVariantName(KernelVariant::kAvx512), "avx512");
}

}  // namespace
}  // namespace carnet
