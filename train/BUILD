load("//bazel:defs.bzl", "carnet_cc_binary", "carnet_cc_library", "carnet_cc_test")

# Private by default; the targets other packages use say so.
package(default_visibility = ["//visibility:private"])

# Run specs shipped with the harness; spec_test loads every one.
filegroup(
    name = "specs",
    srcs = glob(["specs/*.json"]),
)

carnet_cc_library(
    name = "spec",
    visibility = ["//visibility:public"],
    srcs = ["spec.cc"],
    hdrs = ["spec.h"],
    deps = [
        "//core:atomic_file",
        "//core:status_macros",
        "@absl",
        "@nlohmann_json",
        "@xxhash",
    ],
)

carnet_cc_test(
    name = "spec_test",
    torch_pch = True,  # sees LibTorch through its deps' headers
    srcs = ["spec_test.cc"],
    data = [":specs"],
    deps = [
        ":builtin_stages",
        ":spec",
        "@absl",
    ],
)

carnet_cc_library(
    name = "stage",
    srcs = ["stage.cc"],
    hdrs = ["stage.h"],
    deps = [
        ":spec",
        "//core:pt_file",
        "//core:seeding",
        "@absl",
        "@libtorch",
    ],
)

# Checks for degenerate solutions the stages share (a constant decoder, a
# classifier no better than the majority class).
carnet_cc_library(
    name = "health",
    srcs = ["health.cc"],
    hdrs = ["health.h"],
    deps = [
        ":stage",
        "@libtorch",
    ],
)

carnet_cc_test(
    name = "health_test",
    srcs = ["health_test.cc"],
    deps = [
        ":health",
        "@libtorch",
    ],
)

# The fixed columns of metrics.csv, for its writer and its reader (reports/).
carnet_cc_library(
    name = "metrics_columns",
    visibility = ["//visibility:public"],
    hdrs = ["metrics_columns.h"],
)

carnet_cc_library(
    name = "run_dir",
    visibility = ["//visibility:public"],
    srcs = ["run_dir.cc"],
    hdrs = ["run_dir.h"],
    deps = [
        ":metrics_columns",
        ":spec",
        "//core:build_stamp",
        "//core:atomic_file",
        "//core:process_memory",
        "//core:status_macros",
        "//core:torch_runtime",
        "@absl",
        "@mujoco",
        "@opencv",
    ],
)

carnet_cc_test(
    name = "run_dir_test",
    srcs = ["run_dir_test.cc"],
    deps = [
        "//core:testing",
        ":run_dir",
        "//core:atomic_file",
        "//core:process_memory",
        "//core:torch_runtime",
    ],
)

# Finished stages stored once by content and reused by every run with the
# same stage prefix; torch-free.
carnet_cc_library(
    name = "stage_store",
    visibility = ["//visibility:public"],
    srcs = ["stage_store.cc"],
    hdrs = ["stage_store.h"],
    deps = [
        "//core:atomic_file",
        "//core:status_macros",
        "@absl",
        "@nlohmann_json",
        "@xxhash",
    ],
)

carnet_cc_test(
    name = "stage_store_test",
    srcs = ["stage_store_test.cc"],
    deps = [
        "//core:testing",
        ":stage_store",
        "//core:atomic_file",
        "@absl",
    ],
)

# Runs sharing stages through the store: trained once, the same numbers,
# retrained on any key change, a SIGKILL'd shared stage resumed by its next user.
carnet_cc_test(
    name = "shared_stages_test",
    torch_pch = True,  # sees LibTorch through its deps' headers
    size = "medium",
    srcs = ["shared_stages_test.cc"],
    data = [":run"],
    deps = [
        "//core:testing",
        ":engine",
        ":testing",
        ":spec",
        ":stage",
        ":toy_stage",
        "//core:atomic_file",
        "@absl",
        "@nlohmann_json",
    ],
)

carnet_cc_library(
    name = "engine",
    visibility = ["//visibility:public"],
    srcs = ["engine.cc"],
    hdrs = ["engine.h"],
    deps = [
        ":run_dir",
        ":spec",
        ":stage",
        ":stage_store",
        "//core:atomic_file",
        "//core:process_time",
        "//core:progress",
        "//core:seeding",
        "//core:status_macros",
        "//core:torch_runtime",
        "//models:fast_layers",
        "//models:freeze",
        "@absl",
        "@libtorch",
    ],
)

carnet_cc_test(
    name = "engine_test",
    size = "medium",
    srcs = ["engine_test.cc"],
    deps = [
        "//core:testing",
        ":engine",
        ":testing",
        ":run_dir",
        ":toy_stage",
        "//core:atomic_file",
        "//core:pt_file",
        "@absl",
        "@libtorch",
    ],
)

carnet_cc_library(
    name = "toy_stage",
    srcs = ["toy_stage.cc"],
    hdrs = ["toy_stage.h"],
    deps = [
        ":stage",
        "//core:pt_file",
        "//core:status_macros",
        "@absl",
        "@libtorch",
    ],
)

carnet_cc_library(
    name = "builtin_stages",
    torch_pch = True,  # sees LibTorch through its deps' headers
    visibility = ["//visibility:public"],
    srcs = ["builtin_stages.cc"],
    hdrs = ["builtin_stages.h"],
    deps = [
        ":carnet_stages",
        ":stage",
        ":toy_stage",
        ":world_model_stages",
    ],
)

# The data side of the real stages: splits, views, one loader per pass.
carnet_cc_library(
    name = "stage_data",
    srcs = ["stage_data.cc"],
    hdrs = ["stage_data.h"],
    deps = [
        ":stage",
        "//core:atomic_file",
        "//core:seeding",
        "//core:status_macros",
        "//data:action_classes",
        "//data:dataset",
        "//data:loader",
        "//data:model_input",
        "//data:splits",
        "//data:windows",
        "@absl",
        "@libtorch",
    ],
)

# The run spec's model and data sections as models/ and data/ options.
carnet_cc_library(
    name = "model_spec",
    torch_pch = True,  # sees LibTorch through its deps' headers
    visibility = ["//visibility:public"],
    srcs = ["model_spec.cc"],
    hdrs = ["model_spec.h"],
    deps = [
        ":spec",
        ":stage",
        ":stage_data",
        "//baselines/world_models:vae",
        "//baselines/world_models:world_model",
        "//core:status_macros",
        "//data:action_classes",
        "//data:model_input",
        "//data:splits",
        "//data:windows",
        "//losses:ms_ssim",
        "//models:architecture",
        "//models:carnet",
        "//models:carnet_loss",
        "@absl",
    ],
)

carnet_cc_library(
    name = "frozen_feature_classifier",
    srcs = ["frozen_feature_classifier.cc"],
    hdrs = ["frozen_feature_classifier.h"],
    deps = [
        ":health",
        ":stage",
        ":stage_data",
        "//core:seeding",
        "//core:status_macros",
        "//data:loader",
        "//models:controller",
        "@absl",
        "@libtorch",
    ],
)

carnet_cc_library(
    name = "carnet_stages",
    srcs = ["carnet_stages.cc"],
    hdrs = ["carnet_stages.h"],
    deps = [
        "//data:model_input",
        ":frozen_feature_classifier",
        ":model_spec",
        ":stage",
        ":stage_data",
        "//core:image_strip",
        "//core:status_macros",
        "//losses:ms_ssim",
        "//losses:sharpness",
        "//models:autoencoder",
        "//models:carnet",
        "//models:carnet_loss",
        "//models:controller",
        "//models:dream",
        "@absl",
        "@libtorch",
    ],
)

carnet_cc_library(
    name = "world_model_stages",
    srcs = ["world_model_stages.cc"],
    hdrs = ["world_model_stages.h"],
    deps = [
        "//data:model_input",
        ":frozen_feature_classifier",
        ":health",
        ":model_spec",
        ":stage",
        ":stage_data",
        "//baselines/world_models:dream_rollout",
        "//baselines/world_models:vae",
        "//baselines/world_models:world_model",
        "//core:image_strip",
        "//core:seeding",
        "//core:status_macros",
        "//models:dream",
        "@absl",
        "@libtorch",
    ],
)

carnet_cc_binary(
    name = "run",
    torch_pch = True,  # sees LibTorch through its deps' headers
    visibility = ["//visibility:public"],
    srcs = ["run_main.cc"],
    deps = [
        "//core:user_path",
        "//core:stop_signal",
        "//core:flag_checks",
        ":builtin_stages",
        "//core:build_stamp_linked",
        "//core:torch_runtime",
        ":engine",
        "@absl",
    ],
)

# Kills //train:run with SIGKILL at chosen points (mid-epoch, inside a
# checkpoint write, before result.json) and checks that restarting it ends
# with a result.json bitwise equal to an uninterrupted run's.
carnet_cc_test(
    name = "resume_test",
    torch_pch = True,  # sees LibTorch through its deps' headers
    size = "medium",
    srcs = ["resume_test.cc"],
    data = [
        ":run",
        ":specs",
    ],
    deps = [
        "//core:testing",
        ":testing",
        "//core:atomic_file",
        "//data:synthetic",
        "@absl",
    ],
)

carnet_cc_test(
    name = "real_stages_test",
    size = "medium",
    srcs = ["real_stages_test.cc"],
    deps = [
        "//core:testing",
        ":builtin_stages",
        ":engine",
        ":testing",
        "//core:atomic_file",
        "//core:status_macros",
        "//data:synthetic",
        "//envs:recorder",
        "@absl",
        "@libtorch",
    ],
)

carnet_cc_library(
    name = "testing",
    torch_pch = True,  # sees LibTorch through its deps' headers
    testonly = True,
    srcs = ["testing.cc"],
    hdrs = ["testing.h"],
    deps = [
        ":metrics_columns",
        ":stage",
        ":toy_stage",
        "//core:atomic_file",
        "//core:testing",
        "@absl",
        "@gtest",
        "@nlohmann_json",
    ],
)
