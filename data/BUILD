load("//bazel:defs.bzl", "carnet_cc_binary", "carnet_cc_library", "carnet_cc_test")

package(default_visibility = ["//visibility:public"])

# The on-disk format (dataset_format.h documents it) and its writer, used by
# the simulator's recorder and the importers.
carnet_cc_library(
    name = "dataset_writer",
    srcs = [
        "dataset_format.cc",
        "dataset_writer.cc",
    ],
    hdrs = [
        "dataset_format.h",
        "dataset_writer.h",
    ],
    deps = [
        "//core:atomic_file",
        "//core:status_macros",
        "@absl",
        "@nlohmann_json",
        "@xxhash",
    ],
)

carnet_cc_test(
    name = "dataset_writer_test",
    srcs = ["dataset_writer_test.cc"],
    deps = [
        ":dataset_writer",
        "//core:atomic_file",
        "@absl",
        "@nlohmann_json",
        "@xxhash",
    ],
)

carnet_cc_library(
    name = "dataset",
    srcs = ["dataset.cc"],
    hdrs = ["dataset.h"],
    deps = [
        ":dataset_writer",
        "//core:atomic_file",
        "//core:status_macros",
        "@absl",
        "@xxhash",
    ],
)

carnet_cc_test(
    name = "dataset_test",
    srcs = ["dataset_test.cc"],
    deps = [
        ":dataset",
        ":synthetic",
        "//core:atomic_file",
        "@absl",
        "@nlohmann_json",
        "@xxhash",
    ],
)

carnet_cc_library(
    name = "synthetic",
    srcs = ["synthetic.cc"],
    hdrs = ["synthetic.h"],
    deps = [
        ":dataset_writer",
        "//core:seeding",
        "//core:status_macros",
        "@absl",
        "@nlohmann_json",
    ],
)
