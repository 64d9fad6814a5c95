// The FP32 peak of one core, measured: independent fused multiply-adds at the
// widest vector width the CPU runs (AVX-512, else AVX2 + FMA, else SSE), in
// registers, no memory traffic. What //benchmarks:train_step's achieved
// GFLOP/s is a fraction of:
//   bazel run -c opt //benchmarks:peak_flops -- [--seconds=2]
// Prints one JSON line: gflops (one thread), the instruction set, the FMA
// chains in flight. A multiply-add counts 2 FLOP.
#include <immintrin.h>

#include <chrono>
#include <cstdio>
#include <string>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "core/flag_checks.h"
#include "nlohmann/json.hpp"

ABSL_FLAG(int, seconds, 2, "how long to measure");

namespace {

// Chains in flight: enough independent accumulators to cover the FMA
// latency (4 cycles) on two ports, 8+ per port.
constexpr int kChains = 12;
constexpr long kInner = 1 << 16;

using Clock = std::chrono::steady_clock;

template <typename Body>
double MeasureGflops(double seconds, long flops_per_inner, Body body) {
  body(kInner / 64);  // warm up (the frequency settles)
  long rounds = 0;
  const auto start = Clock::now();
  double elapsed = 0;
  do {
    body(kInner);
    ++rounds;
    elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  } while (elapsed < seconds);
  return static_cast<double>(rounds) * kInner * flops_per_inner / elapsed / 1e9;
}

float sink = 0;  // keeps the results alive

__attribute__((target("avx512f"))) void Avx512(long n) {
  __m512 acc[kChains];
  const __m512 a = _mm512_set1_ps(0.9999f), b = _mm512_set1_ps(1e-7f);
  for (int i = 0; i < kChains; ++i) acc[i] = _mm512_set1_ps(static_cast<float>(i));
  for (long k = 0; k < n; ++k) {
    for (int i = 0; i < kChains; ++i) acc[i] = _mm512_fmadd_ps(acc[i], a, b);
  }
  for (int i = 0; i < kChains; ++i) sink += _mm512_reduce_add_ps(acc[i]);
}

__attribute__((target("avx2,fma"))) void Avx2(long n) {
  __m256 acc[kChains];
  const __m256 a = _mm256_set1_ps(0.9999f), b = _mm256_set1_ps(1e-7f);
  for (int i = 0; i < kChains; ++i) acc[i] = _mm256_set1_ps(static_cast<float>(i));
  for (long k = 0; k < n; ++k) {
    for (int i = 0; i < kChains; ++i) acc[i] = _mm256_fmadd_ps(acc[i], a, b);
  }
  alignas(32) float out[8];
  for (int i = 0; i < kChains; ++i) {
    _mm256_store_ps(out, acc[i]);
    for (float v : out) sink += v;
  }
}

// No FMA: a multiply and an add, 4 lanes (counted as 2 FLOP per lane too).
void Sse(long n) {
  __m128 acc[kChains];
  const __m128 a = _mm_set1_ps(0.9999f), b = _mm_set1_ps(1e-7f);
  for (int i = 0; i < kChains; ++i) acc[i] = _mm_set1_ps(static_cast<float>(i));
  for (long k = 0; k < n; ++k) {
    for (int i = 0; i < kChains; ++i) acc[i] = _mm_add_ps(_mm_mul_ps(acc[i], a), b);
  }
  alignas(16) float out[4];
  for (int i = 0; i < kChains; ++i) {
    _mm_store_ps(out, acc[i]);
    for (float v : out) sink += v;
  }
}

}  // namespace

int main(int argc, char** argv) {
  absl::ParseCommandLine(argc, argv);
  carnet::ExitOnFlagErrors("peak_flops", {carnet::FlagInRange("seconds", absl::GetFlag(FLAGS_seconds), 1, 600)});
  const double seconds = absl::GetFlag(FLAGS_seconds);
  __builtin_cpu_init();
  std::string isa;
  double gflops = 0;
  if (__builtin_cpu_supports("avx512f")) {
    isa = "avx512";
    gflops = MeasureGflops(seconds, 2L * 16 * kChains, Avx512);
  } else if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) {
    isa = "avx2_fma";
    gflops = MeasureGflops(seconds, 2L * 8 * kChains, Avx2);
  } else {
    isa = "sse";
    gflops = MeasureGflops(seconds, 2L * 4 * kChains, Sse);
  }
  const nlohmann::json line = {{"benchmark", "peak_flops"}, {"isa", isa},       {"threads", 1},
                               {"chains", kChains},          {"gflops", gflops}, {"seconds", seconds},
                               {"checksum", sink != 0}};
  std::printf("%s\n", line.dump().c_str());
  return 0;
}
