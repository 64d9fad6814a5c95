load("//bazel:defs.bzl", "carnet_cc_binary", "carnet_cc_library", "carnet_cc_test")

package(default_visibility = ["//visibility:public"])

carnet_cc_library(
    name = "sum_tree",
    srcs = ["sum_tree.cc"],
    hdrs = ["sum_tree.h"],
)

carnet_cc_test(
    name = "sum_tree_test",
    srcs = ["sum_tree_test.cc"],
    deps = [
        ":sum_tree",
        "//core:seeding",
    ],
)

carnet_cc_library(
    name = "prioritized_replay",
    srcs = ["prioritized_replay.cc"],
    hdrs = ["prioritized_replay.h"],
    deps = [
        ":sum_tree",
        "//core:status_macros",
        "@absl",
        "@libtorch",
    ],
)

carnet_cc_test(
    name = "prioritized_replay_test",
    srcs = ["prioritized_replay_test.cc"],
    deps = [
        ":prioritized_replay",
        "//core:seeding",
        "@libtorch",
    ],
)
