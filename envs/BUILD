load("//bazel:defs.bzl", "carnet_cc_binary", "carnet_cc_library", "carnet_cc_test")

package(default_visibility = ["//visibility:public"])

carnet_cc_library(
    name = "offscreen_renderer",
    srcs = ["offscreen_renderer.cc"],
    hdrs = ["offscreen_renderer.h"],
    deps = [
        "@absl",
        "@mujoco",
        "@osmesa",
    ],
)

carnet_cc_test(
    name = "offscreen_renderer_test",
    srcs = ["offscreen_renderer_test.cc"],
    deps = [":offscreen_renderer"],
)
