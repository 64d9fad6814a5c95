load("//bazel:defs.bzl", "carnet_cc_binary", "carnet_cc_library", "carnet_cc_test")

# Private by default; the targets other packages use say so.
package(default_visibility = ["//visibility:private"])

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
    visibility = ["//visibility:public"],
    srcs = ["chain_task.cc"],
    hdrs = ["chain_task.h"],
)

carnet_cc_library(
    name = "q_head",
    srcs = ["q_head.cc"],
    hdrs = ["q_head.h"],
    deps = ["@libtorch"],
)

carnet_cc_test(
    name = "q_head_test",
    srcs = ["q_head_test.cc"],
    tags = ["isa"],  # hand-written backward and Adam vs LibTorch's in float32
    deps = [
        ":q_head",
        "@libtorch",
    ],
)

carnet_cc_library(
    name = "dqn_agent",
    visibility = ["//visibility:public"],
    srcs = ["dqn_agent.cc"],
    hdrs = ["dqn_agent.h"],
    deps = [
        ":feature_extractor",
        ":prioritized_replay",
        ":q_head",
        "//core:atomic_file",
        "//core:seeding",
        "//core:status_macros",
        "@absl",
        "@libtorch",
    ],
)

carnet_cc_test(
    name = "dqn_agent_test",
    srcs = ["dqn_agent_test.cc"],
    deps = [
        "//core:testing",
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

carnet_cc_library(
    name = "driving_backbone",
    visibility = ["//visibility:public"],
    srcs = ["driving_backbone.cc"],
    hdrs = ["driving_backbone.h"],
    deps = [
        "//models:freeze",
        "//baselines/world_models:world_model",
        "//core:pt_file",
        "//core:status_macros",
        "//data:action_classes",
        "//data:model_input",
        "//models:architecture",
        "//models:carnet",
        "//models:controller",
        "//models:state_dict",
        "@absl",
        "@libtorch",
        "@xxhash",
    ],
)

carnet_cc_library(
    name = "observation_pipeline",
    visibility = ["//visibility:public"],
    srcs = ["observation_pipeline.cc"],
    hdrs = ["observation_pipeline.h"],
    deps = [
        ":driving_backbone",
        ":frame_window",
        "//core:status_macros",
        "//data:action_classes",
        "//data:model_input",
        "//envs:driving_env",
        "@absl",
        "@libtorch",
    ],
)

carnet_cc_test(
    name = "observation_pipeline_test",
    srcs = ["observation_pipeline_test.cc"],
    data = ["//envs:specs"],
    deps = [
        "//core:testing",
        ":driving_backbone",
        ":observation_pipeline",
        "//models:freeze",
        "//baselines/world_models:world_model",
        "//core:torch_runtime",
        "//data:action_classes",
        "//data:dataset",
        "//data:dataset_writer",
        "//data:loader",
        "//data:model_input",
        "//data:windows",
        "//envs:driving_env",
        "//models:carnet",
        "//models:controller",
        "//models:state_dict",
        "@absl",
        "@libtorch",
    ],
)

carnet_cc_library(
    name = "evaluation",
    srcs = ["evaluation.cc"],
    hdrs = ["evaluation.h"],
    deps = [
        ":observation_pipeline",
        "//core:status_macros",
        "//envs:driving_env",
        "//envs:vehicle",
        "@absl",
        "@libtorch",
        "@nlohmann_json",
    ],
)

# The autopilot, the autopilot through the action classes and a random policy
# under the DQN's reward and evaluation episodes: the tables' reference rows.
carnet_cc_library(
    name = "reference_policies_lib",
    srcs = ["reference_policies.cc"],
    hdrs = ["reference_policies.h"],
    deps = [
        ":evaluation",
        "//core:status_macros",
        "//data:action_classes",
        "//envs:driving_env",
        "//envs:vehicle",
        "@absl",
        "@libtorch",
        "@nlohmann_json",
    ],
)

carnet_cc_test(
    name = "reference_policies_test",
    srcs = ["reference_policies_test.cc"],
    data = ["//envs:specs"],
    deps = [
        "//core:testing",
        ":reference_policies_lib",
        "//envs:driving_env",
        "@nlohmann_json",
    ],
)

# The DQN config: defaults, parsing, ranges.
carnet_cc_library(
    name = "dqn_config",
    srcs = ["dqn_config.cc"],
    hdrs = ["dqn_config.h"],
    deps = [
        ":dqn_agent",
        ":frame_window",
        ":prioritized_replay",
        "//core:status_macros",
        "//data:action_classes",
        "//envs:driving_env",
        "//train:spec",
        "@absl",
        "@nlohmann_json",
    ],
)

carnet_cc_test(
    name = "dqn_config_test",
    srcs = ["dqn_config_test.cc"],
    data = ["//experiments:specs"],
    deps = [
        ":dqn_config",
        "//core:atomic_file",
        "@nlohmann_json",
    ],
)

# eval_curve.csv, train_episodes.csv, the metric rows and the episode strip.
carnet_cc_library(
    name = "dqn_run_files",
    torch_pch = True,  # sees LibTorch through its deps' headers
    srcs = ["dqn_run_files.cc"],
    hdrs = ["dqn_run_files.h"],
    deps = [
        ":evaluation",
        "//core:image_strip",
        "//core:status_macros",
        "@absl",
        "@nlohmann_json",
        "@opencv",
    ],
)

carnet_cc_test(
    name = "dqn_run_files_test",
    torch_pch = True,  # sees LibTorch through its deps' headers
    srcs = ["dqn_run_files_test.cc"],
    deps = [
        ":dqn_run_files",
        ":evaluation",
        "@nlohmann_json",
        "@opencv",
    ],
)

carnet_cc_library(
    name = "dqn_training",
    srcs = ["dqn_training.cc"],
    hdrs = ["dqn_training.h"],
    deps = [
        ":dqn_agent",
        ":dqn_config",
        ":dqn_run_files",
        ":driving_backbone",
        ":evaluation",
        ":observation_pipeline",
        ":reference_policies_lib",
        "//core:atomic_file",
        "//core:json_fields",
        "//core:progress",
        "//core:seeding",
        "//core:status_macros",
        "//core:torch_runtime",
        "//envs:driving_env",
        "//envs:vehicle",
        "//train:run_dir",
        "@absl",
        "@libtorch",
        "@nlohmann_json",
    ],
)

carnet_cc_test(
    name = "dqn_training_test",
    size = "medium",
    srcs = ["dqn_training_test.cc"],
    data = [
        "//envs:specs",
        "//experiments:specs",
    ],
    deps = [
        "//core:testing",
        ":dqn_agent",
        ":driving_backbone",
        ":dqn_training",
        ":evaluation",
        "//core:atomic_file",
        "//core:pt_file",
        "//core:torch_runtime",
        "//models:architecture",
        "//models:carnet",
        "//models:controller",
        "//models:state_dict",
        "@libtorch",
        "@nlohmann_json",
    ],
)

# The backbone (kind, model options, weights) of a finished //train:run stage.
carnet_cc_library(
    name = "run_backbone",
    torch_pch = True,  # sees LibTorch through its deps' headers
    srcs = ["run_backbone.cc"],
    hdrs = ["run_backbone.h"],
    deps = [
        ":driving_backbone",
        "//core:atomic_file",
        "//core:pt_file",
        "//core:status_macros",
        "//train:engine",
        "//train:model_spec",
        "//train:spec",
        "@absl",
    ],
)

carnet_cc_test(
    name = "run_backbone_test",
    srcs = ["run_backbone_test.cc"],
    deps = [
        "//core:testing",
        ":driving_backbone",
        ":run_backbone",
        "//core:atomic_file",
        "//core:pt_file",
        "//train:spec",
        "@libtorch",
    ],
)

# DQN on a frozen backbone from a finished //train:run directory (SPEC 4).
carnet_cc_binary(
    name = "train_dqn",
    torch_pch = True,  # sees LibTorch through its deps' headers
    visibility = ["//visibility:public"],
    srcs = ["train_dqn_main.cc"],
    data = ["//envs:specs"],
    deps = [
        "//core:stop_signal",
        "//core:build_stamp_linked",
        "//core:flag_checks",
        "//core:user_path",
        ":dqn_training",
        ":driving_backbone",
        ":run_backbone",
        "//core:atomic_file",
        "//core:pt_file",
        "//core:status_macros",
        "//models:architecture",
        "@absl",
        "@nlohmann_json",
    ],
)

# //rl:train_dqn SIGKILLed at pseudo-random moments and started again ends
# with the files of an uninterrupted run, bitwise.
carnet_cc_test(
    name = "train_dqn_kill_test",
    size = "medium",
    srcs = ["train_dqn_kill_test.cc"],
    data = [":train_dqn"],
    deps = [
        "//core:atomic_file",
        "//core:pt_file",
        "//core:testing",
        "//core:torch_runtime",
        "//models:architecture",
        "//models:carnet",
        "//models:controller",
        "//models:state_dict",
        "@absl",
        "@libtorch",
        "@nlohmann_json",
    ],
)

# The reference drivers of rl/reference_policies.h on a DQN config's env and
# evaluation seeds, outside a DQN run.
carnet_cc_binary(
    name = "reference_policies",
    torch_pch = True,  # sees LibTorch through its deps' headers
    srcs = ["reference_policies_main.cc"],
    data = ["//envs:specs"],
    deps = [
        "//core:user_path",
        ":dqn_config",
        ":reference_policies_lib",
        "//core:atomic_file",
        "//core:status_macros",
        "@absl",
        "@nlohmann_json",
    ],
)

carnet_cc_test(
    name = "evaluation_test",
    srcs = ["evaluation_test.cc"],
    data = ["//envs:specs"],
    deps = [
        ":driving_backbone",
        ":evaluation",
        ":observation_pipeline",
        "//core:testing",
        "//core:torch_runtime",
        "//envs:driving_env",
        "//envs:vehicle",
        "//models:carnet",
        "//models:state_dict",
        "@libtorch",
        "@nlohmann_json",
    ],
)
