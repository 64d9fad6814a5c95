load("//bazel:defs.bzl", "carnet_cc_library", "carnet_cc_test")

package(default_visibility = ["//visibility:public"])

# Architectures as data (SPEC 1.1 notation); no torch here.
carnet_cc_library(
    name = "architecture",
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
        ":architecture",
        "//core:atomic_file",
    ],
)
