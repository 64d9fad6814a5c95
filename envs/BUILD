load("//bazel:defs.bzl", "carnet_cc_binary", "carnet_cc_library", "carnet_cc_test", "carnet_fuzz_target")

# Private by default; the targets other packages use say so.
package(default_visibility = ["//visibility:private"])

carnet_cc_library(
    name = "offscreen_renderer",
    visibility = ["//visibility:public"],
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
    visibility = ["//visibility:public"],
    srcs = glob(["towns/*.json", "appearances/*.json"]),
)

carnet_cc_library(
    name = "town",
    srcs = ["town.cc"],
    hdrs = ["town.h"],
    data = [":specs"],
    deps = [
        "//core:json_fields",
        ":road_graph",
        "//core:atomic_file",
        "//core:seeding",
        "//core:status_macros",
        "//core:user_path",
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
    visibility = ["//visibility:public"],
    srcs = ["vehicle.cc"],
    hdrs = ["vehicle.h"],
    deps = [
        "//data:action_classes",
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
        "//core:status_macros",
        "//core:testing",
        ":offscreen_renderer",
        ":world",
        "@opencv",
    ],
)

carnet_cc_library(
    name = "traffic",
    srcs = ["traffic.cc"],
    hdrs = ["traffic.h"],
    deps = [
        ":road_graph",
        ":town",
        "@mujoco",
    ],
)

carnet_cc_library(
    name = "autopilot",
    srcs = ["autopilot.cc"],
    hdrs = ["autopilot.h"],
    deps = [
        ":road_graph",
        ":vehicle",
    ],
)

carnet_cc_library(
    name = "driving_env",
    visibility = ["//visibility:public"],
    srcs = ["driving_env.cc"],
    hdrs = ["driving_env.h"],
    deps = [
        ":autopilot",
        ":offscreen_renderer",
        ":road_graph",
        ":traffic",
        ":vehicle",
        ":world",
        "//core:seeding",
        "//core:status_macros",
        "@absl",
        "@mujoco",
        "@opencv",
    ],
)

carnet_cc_test(
    name = "driving_env_test",
    srcs = ["driving_env_test.cc"],
    shard_count = 2,
    deps = [
        "//core:testing",
        ":driving_env",
        ":world",
        "@mujoco",
        "@opencv",
    ],
)

carnet_cc_test(
    name = "vehicle_test",
    srcs = ["vehicle_test.cc"],
    deps = [
        "//core:testing",
        ":vehicle",
        ":world",
    ],
)

carnet_cc_test(
    name = "traffic_test",
    srcs = ["traffic_test.cc"],
    deps = [":traffic"],
)

carnet_cc_test(
    name = "autopilot_test",
    srcs = ["autopilot_test.cc"],
    deps = [":autopilot"],
)

carnet_cc_library(
    name = "recorder",
    visibility = ["//visibility:public"],
    srcs = ["recorder.cc"],
    hdrs = ["recorder.h"],
    deps = [
        ":driving_env",
        "//core:progress",
        "//core:seeding",
        "//core:status_macros",
        "//data:dataset_writer",
        "@absl",
        "@nlohmann_json",
    ],
)

carnet_cc_test(
    name = "recorder_test",
    srcs = ["recorder_test.cc"],
    deps = [
        "//core:testing",
        ":recorder",
        "//data:dataset",
    ],
)

carnet_cc_binary(
    name = "record",
    visibility = ["//visibility:public"],
    srcs = ["record_main.cc"],
    deps = [
        "//core:flag_checks",
        "//core:user_path",
        ":recorder",
        "@absl",
    ],
)

carnet_cc_binary(
    name = "snapshot",
    visibility = ["//visibility:public"],
    srcs = ["snapshot_main.cc"],
    deps = [
        "//core:flag_checks",
        "//core:user_path",
        ":driving_env",
        "//core:atomic_file",
        "//core:status_macros",
        "@absl",
        "@opencv",
    ],
)

# libFuzzer target of the town and appearance readers (core/fuzz_target.h).
carnet_fuzz_target(
    name = "town_fuzz",
    srcs = ["town_fuzz.cc"],
    data = [":specs"],
    deps = [
        ":town",
        ":world",
        "//core:atomic_file",
        "@absl",
    ],
    dict = "town_fuzz.dict",
    runs = 5000,
)
