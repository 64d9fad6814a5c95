load("//bazel:defs.bzl", "carnet_cc_binary", "carnet_cc_library", "carnet_cc_test")

# Proves the stack end to end: a MuJoCo scene rendered headless through
# OSMesa, filtered by a LibTorch convolution, written as a PNG by OpenCV.
carnet_cc_library(
    name = "stack_check_lib",
    srcs = ["stack_check.cc"],
    hdrs = ["stack_check.h"],
    deps = [
        "//core:atomic_file",
        "//core:status_macros",
        "//core:torch_runtime",
        "//envs:offscreen_renderer",
        "@absl",
        "@libtorch",
        "@mujoco",
        "@opencv",
    ],
)

carnet_cc_binary(
    name = "stack_check",
    srcs = ["stack_check_main.cc"],
    visibility = ["//tools:__pkg__"],  # binary_flags_test
    deps = [
        "//core:flag_checks",
        ":stack_check_lib",
        "//core:torch_runtime",
        "@absl",
    ],
)

carnet_cc_test(
    name = "stack_check_test",
    srcs = ["stack_check_test.cc"],
    deps = [
        "//core:testing",
        ":stack_check_lib",
        "//core:atomic_file",
        "@opencv",
    ],
)
