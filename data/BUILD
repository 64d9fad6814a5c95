load("//bazel:defs.bzl", "carnet_cc_binary", "carnet_cc_library", "carnet_cc_test", "carnet_fuzz_target")

# Private by default; the targets other packages use say so.
package(default_visibility = ["//visibility:private"])

# The on-disk format (dataset_format.h documents it) and its writer, used by
# the simulator's recorder and the importers.
carnet_cc_library(
    name = "dataset_writer",
    visibility = ["//visibility:public"],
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
        "//core:json_fields",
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
        "//core:testing",
        ":dataset_writer",
        "//core:atomic_file",
        "@absl",
        "@nlohmann_json",
        "@xxhash",
    ],
)

carnet_cc_library(
    name = "dataset",
    visibility = ["//visibility:public"],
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
        "//core:testing",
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
    visibility = ["//visibility:public"],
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

carnet_cc_library(
    name = "action_classes",
    visibility = ["//visibility:public"],
    srcs = ["action_classes.cc"],
    hdrs = ["action_classes.h"],
)

carnet_cc_test(
    name = "action_classes_test",
    srcs = ["action_classes_test.cc"],
    deps = [":action_classes"],
)

carnet_cc_library(
    name = "permutation",
    srcs = ["permutation.cc"],
    hdrs = ["permutation.h"],
)

carnet_cc_test(
    name = "permutation_test",
    srcs = ["permutation_test.cc"],
    deps = [":permutation"],
)

carnet_cc_library(
    name = "windows",
    visibility = ["//visibility:public"],
    srcs = ["windows.cc"],
    hdrs = ["windows.h"],
    deps = ["@absl"],
)

carnet_cc_test(
    name = "windows_test",
    srcs = ["windows_test.cc"],
    deps = [":windows"],
)

carnet_cc_library(
    name = "splits",
    visibility = ["//visibility:public"],
    srcs = ["splits.cc"],
    hdrs = ["splits.h"],
    deps = [
        ":action_classes",
        ":dataset",
        ":permutation",
        ":windows",
        "//core:status_macros",
        "@absl",
        "@nlohmann_json",
    ],
)

carnet_cc_test(
    name = "splits_test",
    srcs = ["splits_test.cc"],
    deps = [
        "//core:testing",
        ":permutation",
        ":splits",
        ":synthetic",
        "@absl",
        "@nlohmann_json",
    ],
)

carnet_cc_binary(
    name = "verify",
    visibility = ["//visibility:public"],
    srcs = ["verify_main.cc"],
    deps = [
        "//core:user_path",
        "//core:flag_checks",
        ":dataset",
        ":splits",
        "//core:progress",
        "//core:seeding",
        "@absl",
        "@nlohmann_json",
    ],
)

carnet_cc_binary(
    name = "make_synthetic",
    visibility = ["//visibility:public"],
    srcs = ["make_synthetic_main.cc"],
    deps = [
        "//core:user_path",
        "//core:flag_checks",
        ":synthetic",
        "@absl",
    ],
)

# The tools end to end: verify passes on a fresh dataset and fails, naming
# the shard, once a byte of it is changed.
sh_test(
    name = "verify_test",
    size = "small",
    srcs = ["verify_test.sh"],
    data = [
        ":make_synthetic",
        ":verify",
    ],
)

# A step as the models take it (frame resize and scale, sensor vector), for
# training (the loader) and acting (rl/observation_pipeline) alike.
carnet_cc_library(
    name = "model_input",
    visibility = ["//visibility:public"],
    srcs = ["model_input.cc"],
    hdrs = ["model_input.h"],
    deps = [
        "@libtorch",
        "@opencv",
    ],
)

carnet_cc_test(
    name = "model_input_test",
    srcs = ["model_input_test.cc"],
    deps = [
        ":model_input",
        "@libtorch",
        "@opencv",
    ],
)

carnet_cc_library(
    name = "loader",
    visibility = ["//visibility:public"],
    srcs = ["loader.cc"],
    hdrs = ["loader.h"],
    deps = [
        ":action_classes",
        ":dataset",
        ":model_input",
        ":permutation",
        ":windows",
        "//core:seeding",
        "//core:status_macros",
        "@absl",
        "@libtorch",
    ],
)

carnet_cc_test(
    name = "loader_test",
    srcs = ["loader_test.cc"],
    deps = [
        "//core:testing",
        ":loader",
        ":synthetic",
        "@absl",
        "@libtorch",
    ],
)

carnet_cc_library(
    name = "udacity_common",
    srcs = ["udacity_common.cc"],
    hdrs = ["udacity_common.h"],
    deps = [
        ":dataset_writer",
        "//core:status_macros",
        "@absl",
        "@opencv",
    ],
)

carnet_cc_test(
    name = "udacity_common_test",
    srcs = ["udacity_common_test.cc"],
    deps = [
        "//core:testing",
        ":dataset",
        ":udacity_common",
        "@absl",
        "@opencv",
    ],
)

carnet_cc_library(
    name = "udacity_csv",
    srcs = ["udacity_csv.cc"],
    hdrs = ["udacity_csv.h"],
    deps = [
        ":dataset_writer",
        ":udacity_common",
        "//core:status_macros",
        "@absl",
        "@opencv",
    ],
)

carnet_cc_test(
    name = "udacity_csv_test",
    srcs = ["udacity_csv_test.cc"],
    deps = [
        "//core:testing",
        ":dataset",
        ":udacity_csv",
        "@absl",
        "@opencv",
    ],
)

carnet_cc_library(
    name = "ros_message",
    srcs = ["ros_message.cc"],
    hdrs = ["ros_message.h"],
    deps = [
        "//core:status_macros",
        "@absl",
    ],
)

carnet_cc_test(
    name = "ros_message_test",
    srcs = ["ros_message_test.cc"],
    deps = [":ros_message"],
)

carnet_cc_library(
    name = "udacity_bag",
    srcs = ["udacity_bag.cc"],
    hdrs = ["udacity_bag.h"],
    deps = [
        ":dataset_writer",
        ":ros_message",
        ":udacity_common",
        "//core:status_macros",
        "@absl",
        "@opencv",
        "@rosbag",
    ],
)

# Small Udacity-style bags written by hand (tests, the bag fuzz target).
carnet_cc_library(
    name = "udacity_bag_testing",
    testonly = True,
    srcs = ["udacity_bag_testing.cc"],
    hdrs = ["udacity_bag_testing.h"],
    deps = [
        "@opencv",
        "@rosbag",
    ],
)

carnet_cc_test(
    name = "udacity_bag_test",
    srcs = ["udacity_bag_test.cc"],
    deps = [
        "//core:testing",
        ":dataset",
        ":udacity_bag",
        ":udacity_bag_testing",
        "//core:atomic_file",
        "@absl",
        "@rosbag",
    ],
)

carnet_cc_binary(
    name = "import_udacity",
    visibility = ["//visibility:public"],
    srcs = ["import_udacity_main.cc"],
    deps = [
        "//core:user_path",
        "//core:flag_checks",
        ":dataset_writer",
        ":udacity_bag",
        ":udacity_csv",
        "@absl",
        "@nlohmann_json",
    ],
)

carnet_cc_test(
    name = "synthetic_test",
    srcs = ["synthetic_test.cc"],
    deps = [
        "//core:testing",
        ":action_classes",
        ":dataset",
        ":synthetic",
        "//core:atomic_file",
        "@absl",
    ],
)

# libFuzzer targets of the readers of outside input (core/fuzz_target.h):
# each is a binary and a test (`<name>_test`, tagged "fuzz").
carnet_fuzz_target(
    name = "ros_message_fuzz",
    srcs = ["ros_message_fuzz.cc"],
    deps = [
        ":ros_message",
        ":udacity_bag_testing",
        "@absl",
    ],
    dict = "ros_message_fuzz.dict",
    runs = 50000,
    size = "small",
)

carnet_fuzz_target(
    name = "dataset_fuzz",
    srcs = ["dataset_fuzz.cc"],
    deps = [
        ":dataset",
        ":dataset_writer",
        "@absl",
        "@nlohmann_json",
        "@xxhash",
    ],
    dict = "dataset_fuzz.dict",
    runs = 5000,
)

carnet_fuzz_target(
    name = "udacity_bag_fuzz",
    srcs = ["udacity_bag_fuzz.cc"],
    deps = [
        ":dataset_writer",
        ":udacity_bag",
        ":udacity_bag_testing",
        ":udacity_common",
        "@absl",
    ],
    dict = "udacity_bag_fuzz.dict",
    runs = 600,
    # rosbag_storage allocates and fills a chunk's declared size before it
    # reads it: a corrupt size costs seconds (more under ASan), not forever.
    timeout_s = 60,
)

carnet_fuzz_target(
    name = "udacity_csv_fuzz",
    srcs = ["udacity_csv_fuzz.cc"],
    deps = [
        ":dataset_writer",
        ":udacity_common",
        ":udacity_csv",
        "@absl",
        "@opencv",
    ],
    dict = "udacity_csv_fuzz.dict",
    runs = 5000,
)
