load("//bazel:defs.bzl", "carnet_cc_binary", "carnet_cc_library", "carnet_cc_test")

# Private by default; the targets other packages use say so.
package(default_visibility = ["//visibility:private"])

# Fixture directory -> per-output parity checks against models and losses.
carnet_cc_library(
    name = "parity",
    srcs = ["parity.cc"],
    hdrs = ["parity.h"],
    deps = [
        "//core:golden_tolerance",
        "//core:pt_file",
        "//core:status_macros",
        "//losses:ms_ssim",
        "//models:autoencoder",
        "//models:carnet",
        "//models:carnet_loss",
        "//models:controller",
        "//models:state_dict",
        "@absl",
        "@libtorch",
    ],
)

carnet_cc_test(
    name = "parity_test",
    srcs = ["parity_test.cc"],
    data = ["//testdata/golden"],
    deps = [
        "//core:testing",
        ":parity",
        "//core:atomic_file",
        "//core:pt_file",
        "@absl",
        "@libtorch",
    ],
)

carnet_cc_binary(
    name = "check_parity",
    srcs = ["check_parity_main.cc"],
    data = ["//testdata/golden"],
    deps = [
        "//core:flag_checks",
        "//core:user_path",
        ":parity",
        "//core:torch_runtime",
        "@absl",
    ],
)

carnet_cc_binary(
    name = "param_count",
    torch_pch = True,  # sees LibTorch through its deps' headers
    visibility = ["//visibility:public"],
    srcs = ["param_count_main.cc"],
    deps = [
        "//baselines/world_models:param_rows",
        "//core:atomic_file",
        "//models:param_table",
        "@absl",
    ],
)

# Every binary refuses out-of-range flags (core/flag_checks.h): exit 2, a
# message naming flag and value, nothing written.
sh_test(
    name = "binary_flags_test",
    size = "small",
    srcs = ["binary_flags_test.sh"],
    data = [
        "//core:expect_refusal.sh",
        ":check_parity",
        "//baselines/world_models:dream",
        "//data:import_udacity",
        "//data:make_synthetic",
        "//data:verify",
        "//envs:record",
        "//envs:snapshot",
        "//experiments:runner",
        "//rl:train_dqn",
        "//tools/stack_check",
        "//train:run",
    ],
)

# A long suite run outside the work tree as a list of sittings that a later
# session resumes with the same binaries (build, start, pause, cont, status).
sh_binary(
    name = "suite_sittings",
    srcs = ["suite_sittings.sh"],
)

sh_test(
    name = "suite_sittings_test",
    size = "small",
    srcs = ["suite_sittings_test.sh"],
    data = ["suite_sittings.sh"],
)
