load("//bazel:defs.bzl", "carnet_cc_library", "carnet_cc_test")

package(default_visibility = ["//visibility:public"])

# MS-SSIM / SSIM and the MS-SSIM loss (SPEC 1.6).
carnet_cc_library(
    name = "ms_ssim",
    srcs = [
        "ms_ssim.cc",
        "ms_ssim_internal.h",
        "ms_ssim_reference.cc",
    ],
    hdrs = ["ms_ssim.h"],
    deps = [
        "@absl",
        "@libtorch",
    ],
)

carnet_cc_test(
    name = "ms_ssim_test",
    srcs = ["ms_ssim_test.cc"],
    data = ["@shared//:golden"],
    deps = [
        ":ms_ssim",
        "//core:pt_file",
        "@libtorch",
    ],
)
