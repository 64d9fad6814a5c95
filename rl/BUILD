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

carnet_cc_library(
    name = "feature_extractor",
    srcs = ["feature_extractor.cc"],
    hdrs = ["feature_extractor.h"],
    deps = ["@libtorch"],
)

carnet_cc_library(
    name = "chain_task",
    srcs = ["chain_task.cc"],
    hdrs = ["chain_task.h"],
)

carnet_cc_library(
    name = "dqn_agent",
    srcs = ["dqn_agent.cc"],
    hdrs = ["dqn_agent.h"],
    deps = [
        ":feature_extractor",
        ":prioritized_replay",
        "//core:atomic_file",
        "//core:seeding",
        "//core:status_macros",
        "@absl",
        "@libtorch",
    ],
)

carnet_cc_test(
    name = "dqn_agent_test",
    # About 10 s of CPU (1,150 learner updates); "medium" only so that a
    # heavily shared machine does not hit the 60 s limit of "small".
    size = "medium",
    srcs = ["dqn_agent_test.cc"],
    deps = [
        ":chain_task",
        ":dqn_agent",
        "//core:torch_runtime",
        "@libtorch",
    ],
)

carnet_cc_library(
    name = "frame_window",
    srcs = ["frame_window.cc"],
    hdrs = ["frame_window.h"],
)

carnet_cc_test(
    name = "frame_window_test",
    srcs = ["frame_window_test.cc"],
    deps = [":frame_window"],
)
