# Project build macros (defs.bzl) and LibTorch precompiled (torch_pch.bzl).

load("@libtorch//:pch.bzl", "TORCH_PCH_INCLUDE_ROOT")
load(":defs.bzl", "CARNET_COPTS", "carnet_cc_test")
load(":torch_pch.bzl", "torch_pch")

exports_files(["run_args.sh"])

# Only where LibTorch's headers are in a system include dir (Debian's): see
# TORCH_PCH_INCLUDE_ROOT in third_party/system_libs.bzl.
torch_pch(
    name = "torch_pch",
    copts = CARNET_COPTS,
    include_root = TORCH_PCH_INCLUDE_ROOT,
    visibility = ["//visibility:public"],
    deps = ["@libtorch"],
) if TORCH_PCH_INCLUDE_ROOT else None

carnet_cc_test(
    name = "torch_pch_test",
    srcs = ["torch_pch_test.cc"],
    deps = ["@libtorch"],
) if TORCH_PCH_INCLUDE_ROOT else None
