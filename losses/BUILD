load("//bazel:defs.bzl", "carnet_cc_library", "carnet_cc_test")

# Private by default; the targets other packages use say so.
package(default_visibility = ["//visibility:private"])

# MS-SSIM / SSIM and the MS-SSIM loss (SPEC 1.6): the public API, the
# reference implementation (torch ops) and the fast one (the kernel below).
carnet_cc_library(
    name = "ms_ssim",
    visibility = ["//visibility:public"],
    srcs = [
        "ms_ssim.cc",
        "ms_ssim_fast.cc",
        "ms_ssim_internal.h",
        "ms_ssim_reference.cc",
    ],
    hdrs = ["ms_ssim.h"],
    deps = [
        ":ms_ssim_kernel",
        "@absl",
        "@libtorch",
    ],
)

carnet_cc_test(
    name = "ms_ssim_test",
    srcs = ["ms_ssim_test.cc"],
    data = ["//testdata/golden"],
    deps = [
        ":ms_ssim",
        "//core:golden_tolerance",
        "//core:pt_file",
        "@libtorch",
    ],
)

carnet_cc_test(
    name = "ms_ssim_reference_test",
    srcs = ["ms_ssim_reference_test.cc"],
    data = ["//testdata/golden"],
    deps = [
        ":ms_ssim",
        "//core:golden_tolerance",
        "//core:pt_file",
        "@libtorch",
    ],
)

carnet_cc_test(
    name = "ms_ssim_fast_test",
    srcs = ["ms_ssim_fast_test.cc"],
    tags = ["isa"],  # fused kernel vs the torch-ops formulation in float32
    deps = [
        ":ms_ssim",
        ":ms_ssim_kernel",
        "@libtorch",
    ],
)

# One plane's MS-SSIM and its gradient on the CPU, compiled for the baseline
# instruction set and for AVX2 (picked at run time, capped by
# CARNET_MAX_CPU_ISA: core/cpu_isa.h). No FMA contraction: every
# variant then does the same IEEE operations per pixel, so results are
# bitwise the same on every x86-64 CPU, and x == y gives exactly 1 (a fused
# multiply-add on one side of the SSIM ratio only would break its symmetry).
carnet_cc_library(
    name = "ms_ssim_kernel",
    srcs = [
        "ms_ssim_kernel.cc",
        "ms_ssim_kernel_avx2.cc",
        "ms_ssim_kernel_avx512.cc",
        "ms_ssim_kernel_body.inc",
        "ms_ssim_kernel_generic.cc",
        "ms_ssim_kernel_variants.h",
    ],
    hdrs = ["ms_ssim_kernel.h"],
    copts = [
        "-O3",
        "-ffp-contract=off",
    ],
    deps = ["//core:cpu_isa"],
)

# The blur measure of reconstructions (no image loss trains on it): the
# ratio of their mean gradient magnitude to their targets'.
carnet_cc_library(
    name = "sharpness",
    visibility = ["//visibility:public"],
    srcs = ["sharpness.cc"],
    hdrs = ["sharpness.h"],
    deps = [
        "@absl",
        "@libtorch",
    ],
)

carnet_cc_test(
    name = "sharpness_test",
    srcs = ["sharpness_test.cc"],
    deps = [
        ":sharpness",
        "@libtorch",
    ],
)
