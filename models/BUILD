load("//bazel:defs.bzl", "carnet_cc_library", "carnet_cc_test")

# Private by default; the targets other packages use say so.
package(default_visibility = ["//visibility:private"])

# Architectures as data (SPEC 1.1 notation); no torch here.
carnet_cc_library(
    name = "architecture",
    visibility = ["//visibility:public"],
    srcs = [
        "architecture.cc",
        "builtin_architectures.cc",
        "builtin_architectures.h",
    ],
    hdrs = ["architecture.h"],
    deps = [
        "//core:atomic_file",
        "//core:status_macros",
        "@absl",
    ],
)

carnet_cc_test(
    name = "architecture_test",
    srcs = ["architecture_test.cc"],
    deps = [
        "//core:testing",
        ":architecture",
        "//core:atomic_file",
    ],
)

carnet_cc_library(
    name = "testing",
    testonly = True,
    hdrs = ["testing.h"],
    deps = [
        "//core:golden_tolerance",
        "//core:pt_file",
        "@gtest",
        "@libtorch",
    ],
)

# SPEC 1.2's local self-attention layer.
carnet_cc_library(
    name = "attention",
    srcs = ["attention.cc"],
    hdrs = ["attention.h"],
    deps = ["@libtorch"],
)

carnet_cc_test(
    name = "attention_test",
    srcs = ["attention_test.cc"],
    data = ["//testdata/golden"],
    deps = [
        ":attention",
        ":autoencoder",
        ":testing",
        ":state_dict",
        "@libtorch",
    ],
)

# The batch norm's loops, compiled for the baseline and for AVX2 (picked at
# run time, capped by CARNET_MAX_CPU_ISA: core/cpu_isa.h). No FMA
# contraction: every variant does the same IEEE operations per element (and
# the ReLU mask recomputed in backward is the forward's, bit for bit).
carnet_cc_library(
    name = "batch_norm_kernel",
    srcs = [
        "batch_norm_kernel.cc",
        "batch_norm_kernel_avx2.cc",
        "batch_norm_kernel_avx512.cc",
        "batch_norm_kernel_body.inc",
        "batch_norm_kernel_generic.cc",
        "batch_norm_kernel_variants.h",
    ],
    hdrs = ["batch_norm_kernel.h"],
    copts = [
        "-O3",
        "-ffp-contract=off",
    ],
    deps = ["//core:cpu_isa"],
)

carnet_cc_test(
    name = "batch_norm_kernel_test",
    srcs = ["batch_norm_kernel_test.cc"],
    tags = ["isa"],
    deps = [
        ":batch_norm_kernel",
        "//core:cpu_isa",
    ],
)

# Faster CPU forms of the autoencoder's layers (same function, oneDNN paths).
carnet_cc_library(
    name = "fast_layers",
    visibility = ["//visibility:public"],
    srcs = ["fast_layers.cc"],
    hdrs = ["fast_layers.h"],
    # Vectorised batch-norm loops; no FMA contraction, so that the ReLU mask
    # recomputed in backward is the forward's, bit for bit.
    copts = [
        "-O3",
        "-ffp-contract=off",
    ],
    deps = [
        ":batch_norm_kernel",
        "@libtorch",
    ],
)

carnet_cc_test(
    name = "fast_layers_test",
    srcs = ["fast_layers_test.cc"],
    tags = ["isa"],  # fast vs LibTorch layers in float32
    deps = [
        ":architecture",
        ":autoencoder",
        ":fast_layers",
        "//core:torch_runtime",
        "@libtorch",
    ],
)

# The convolutional autoencoder built from an Architecture.
carnet_cc_library(
    name = "autoencoder",
    visibility = ["//visibility:public"],
    srcs = ["autoencoder.cc"],
    hdrs = ["autoencoder.h"],
    deps = [
        ":architecture",
        ":attention",
        ":fast_layers",
        "@libtorch",
    ],
)

carnet_cc_test(
    name = "autoencoder_test",
    srcs = ["autoencoder_test.cc"],
    data = ["//testdata/golden"],
    deps = [
        ":autoencoder",
        ":testing",
        ":state_dict",
        "//core:torch_runtime",
        "@libtorch",
    ],
)

# Reference state dicts -> our modules (name mapping), our checkpoints.
carnet_cc_library(
    name = "state_dict",
    visibility = ["//visibility:public"],
    srcs = ["state_dict.cc"],
    hdrs = ["state_dict.h"],
    deps = [
        "//core:pt_file",
        "//core:status_macros",
        "@absl",
        "@libtorch",
    ],
)

carnet_cc_test(
    name = "state_dict_test",
    srcs = ["state_dict_test.cc"],
    data = ["//testdata/golden"],
    deps = [
        "//core:testing",
        ":autoencoder",
        ":testing",
        ":state_dict",
        "@libtorch",
    ],
)

# SPEC 1.3: autoencoder + GRU/LSTM, sensor fusion, action conditioning.
carnet_cc_library(
    name = "carnet",
    visibility = ["//visibility:public"],
    srcs = ["carnet.cc"],
    hdrs = ["carnet.h"],
    deps = [
        ":architecture",
        ":autoencoder",
        "@libtorch",
    ],
)

carnet_cc_test(
    name = "carnet_test",
    srcs = ["carnet_test.cc"],
    data = ["//testdata/golden"],
    deps = [
        ":carnet",
        ":testing",
        ":state_dict",
        "//core:torch_runtime",
        "@libtorch",
    ],
)

# SPEC 1.4: imitation controller on a frozen CARNet.
carnet_cc_library(
    name = "controller",
    visibility = ["//visibility:public"],
    srcs = ["controller.cc"],
    hdrs = ["controller.h"],
    deps = [
        ":carnet",
        "@libtorch",
    ],
)

carnet_cc_test(
    name = "controller_test",
    srcs = ["controller_test.cc"],
    data = ["//testdata/golden"],
    deps = [
        ":controller",
        ":testing",
        ":state_dict",
        "@libtorch",
    ],
)

# SPEC 1.3's loss (reference and paper forms) on MS-SSIM from //losses.
carnet_cc_library(
    name = "carnet_loss",
    visibility = ["//visibility:public"],
    srcs = ["carnet_loss.cc"],
    hdrs = ["carnet_loss.h"],
    deps = [
        ":carnet",
        "//losses:ms_ssim",
        "@libtorch",
    ],
)

carnet_cc_test(
    name = "carnet_loss_test",
    srcs = ["carnet_loss_test.cc"],
    data = ["//testdata/golden"],
    deps = [
        ":carnet_loss",
        ":testing",
        ":state_dict",
        "//core:torch_runtime",
        "@libtorch",
    ],
)

carnet_cc_test(
    name = "fast_layers_golden_test",
    srcs = ["fast_layers_golden_test.cc"],
    data = ["//testdata/golden"],
    deps = [
        ":autoencoder",
        ":fast_layers",
        ":testing",
        ":state_dict",
        "//core:torch_runtime",
        "@libtorch",
    ],
)

# Trainable parameters per model variant, as rows of (name, factory).
carnet_cc_library(
    name = "param_table",
    visibility = ["//visibility:public"],
    srcs = ["param_table.cc"],
    hdrs = ["param_table.h"],
    deps = [
        ":architecture",
        ":autoencoder",
        ":carnet",
        ":controller",
        ":state_dict",
        "@absl",
        "@libtorch",
    ],
)

carnet_cc_test(
    name = "param_table_test",
    torch_pch = True,  # sees LibTorch through its deps' headers
    srcs = ["param_table_test.cc"],
    deps = [":param_table"],
)

# What "frozen" means for sequential training, and the API to do it (the
# training engine, World Models' stages, DQN's backbone).
carnet_cc_library(
    name = "freeze",
    visibility = ["//visibility:public"],
    srcs = ["freeze.cc"],
    hdrs = ["freeze.h"],
    deps = [
        "@absl",
        "@libtorch",
    ],
)

carnet_cc_test(
    name = "freeze_test",
    srcs = ["freeze_test.cc"],
    deps = [
        ":freeze",
        "@libtorch",
    ],
)

# CARNet's open-loop dream rollout and the options every dream shares.
carnet_cc_library(
    name = "dream",
    visibility = ["//visibility:public"],
    srcs = ["dream.cc"],
    hdrs = ["dream.h"],
    deps = [
        ":carnet",
        "@absl",
        "@libtorch",
    ],
)

carnet_cc_test(
    name = "dream_test",
    srcs = ["dream_test.cc"],
    deps = [
        ":architecture",
        ":carnet",
        ":dream",
        "@libtorch",
    ],
)

# FLOPs of the autoencoder and the joint step, counted from the architecture
# (the benchmarks' achieved GFLOP/s).
carnet_cc_library(
    name = "flops",
    visibility = ["//visibility:public"],
    srcs = ["flops.cc"],
    hdrs = ["flops.h"],
    deps = [":architecture"],
)

carnet_cc_test(
    name = "flops_test",
    srcs = ["flops_test.cc"],
    deps = [
        ":architecture",
        ":flops",
    ],
)
