// The tolerances float32 allows against the reference fixtures
// (testdata/golden/README.md) on any x86-64 machine. oneDNN and ATen pick
// their kernels by the CPU's instruction set, so float32 summation order, and
// with it rounding, differs from machine to machine: these bounds were
// measured across machines and instruction sets (the README's figures, and
// ci/isa_caps running the golden tests as SSE4.1, AVX, AVX2 and AVX-512
// machines), never tuned to one. One table, used by the golden tests and by
// //tools:check_parity, which prints each check's `why`.
#ifndef CARNET_CORE_GOLDEN_TOLERANCE_H_
#define CARNET_CORE_GOLDEN_TOLERANCE_H_

namespace carnet {

struct GoldenTolerance {
  double bound;     // absolute, or relative to the expected's largest |value|
  bool relative;
  const char* why;
};

// Eval-mode latents, losses, logits and MS-SSIM values.
inline constexpr GoldenTolerance kEvalValue{1e-5, false, "eval-mode value: float32 (golden README)"};
// Eval-mode decoded images (13 more layers of rounding than the latent).
inline constexpr GoldenTolerance kEvalImage{1e-4, false, "eval-mode image: float32 (golden README)"};
// Train-mode (batch-statistics) outputs: batch norm over 2 images through 13
// layers amplifies float32 rounding about 1000x. The reference's own
// outputs lie up to 1e-4 / 4e-4 from a float64 computation of the same
// function, and machines with other instruction sets were measured up to
// 1.7e-4 / 6.9e-4 from the fixtures.
inline constexpr GoldenTolerance kTrainLatent{5e-4, false,
                                              "train-mode latent: batch norm over 2 images amplifies float32 "
                                              "rounding ~1000x; 1.7e-4 measured across CPUs (golden README)"};
inline constexpr GoldenTolerance kTrainImage{2e-3, false,
                                             "train-mode image: as the train-mode latent; 6.9e-4 measured across "
                                             "CPUs (golden README)"};
// Gradients through the op-for-op reference formulation, relative to the
// gradient's scale: 3.9e-6 measured between two machines.
inline constexpr GoldenTolerance kGradient{1e-5, true,
                                           "gradient, relative to its scale: 3.9e-6 measured across CPUs "
                                           "(golden README)"};
// Gradients of the fused MS-SSIM kernel (another float32 formulation): the
// fixture's own gradient lies 7.7e-6 of its scale from float64 (flat regions
// make the SSIM ratio's denominator about C2, which amplifies rounding), the
// kernel ~1e-5 from the fixture.
inline constexpr GoldenTolerance kFusedGradient{2e-5, true,
                                                "gradient of the fused kernel, relative to its scale: the fixture "
                                                "itself lies 7.7e-6 from float64"};

}  // namespace carnet

#endif  // CARNET_CORE_GOLDEN_TOLERANCE_H_
