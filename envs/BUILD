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

carnet_cc_library(
    name = "road_graph",
    srcs = ["road_graph.cc"],
    hdrs = ["road_graph.h"],
    deps = ["@absl"],
)

carnet_cc_test(
    name = "road_graph_test",
    srcs = ["road_graph_test.cc"],
    deps = [":road_graph"],
)

filegroup(
    name = "specs",
    srcs = glob(["towns/*.json", "appearances/*.json"]),
)

carnet_cc_library(
    name = "town",
    srcs = ["town.cc"],
    hdrs = ["town.h"],
    data = [":specs"],
    deps = [
        ":road_graph",
        "//core:atomic_file",
        "//core:status_macros",
        "@absl",
        "@nlohmann_json",
    ],
)

carnet_cc_test(
    name = "town_test",
    srcs = ["town_test.cc"],
    deps = [":town"],
)

carnet_cc_library(
    name = "vehicle",
    srcs = ["vehicle.cc"],
    hdrs = ["vehicle.h"],
    deps = [
        "@absl",
        "@mujoco",
    ],
)

carnet_cc_library(
    name = "world",
    srcs = ["world.cc"],
    hdrs = ["world.h"],
    deps = [
        ":town",
        ":vehicle",
        "//core:seeding",
        "@absl",
        "@mujoco",
    ],
)

carnet_cc_test(
    name = "world_test",
    srcs = ["world_test.cc"],
    deps = [
        ":offscreen_renderer",
        ":world",
        "@opencv",
    ],
)
