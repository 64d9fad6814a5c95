load("//bazel:defs.bzl", "carnet_cc_binary")

carnet_cc_binary(
    name = "loader",
    srcs = ["loader_main.cc"],
    deps = [
        "//core:process_memory",
        "//core:flag_checks",
        "//core:progress",
        "//data:dataset",
        "//data:loader",
        "//data:synthetic",
        "//data:windows",
        "@absl",
        "@nlohmann_json",
    ],
)

# Simulator env steps/s (physics + rendering + observation); one JSON line.
carnet_cc_binary(
    name = "env_step",
    srcs = ["env_step_main.cc"],
    deps = [
        "//core:process_memory",
        "//core:flag_checks",
        "//envs:driving_env",
        "@absl",
        "@nlohmann_json",
    ],
)

# DQN agent steps/s and learner updates/s on the chain task; one JSON line.
carnet_cc_binary(
    name = "dqn",
    srcs = ["dqn_main.cc"],
    deps = [
        "//core:process_memory",
        "//core:flag_checks",
        "//core:torch_runtime",
        "//rl:chain_task",
        "//rl:dqn_agent",
        "@absl",
        "@libtorch",
        "@nlohmann_json",
    ],
)

carnet_cc_binary(
    name = "ms_ssim",
    srcs = ["ms_ssim_main.cc"],
    deps = [
        "//core:process_memory",
        "//core:flag_checks",
        "//core:torch_runtime",
        "//losses:ms_ssim",
        "@absl",
        "@libtorch",
        "@nlohmann_json",
    ],
)

# One CARNet joint training step (forward, loss, backward, Adam); one JSON line.
carnet_cc_binary(
    name = "train_step",
    srcs = ["train_step_main.cc"],
    deps = [
        "//core:cpu_isa",
        "//core:process_memory",
        "//core:flag_checks",
        "//core:pt_file",
        "//core:torch_runtime",
        "//core:user_path",
        "//losses:ms_ssim",
        "//models:architecture",
        "//models:carnet",
        "//models:carnet_loss",
        "//models:fast_layers",
        "//models:flops",
        "//models:state_dict",
        "@absl",
        "@libtorch",
        "@nlohmann_json",
    ],
)

# One core's FP32 peak: FMA chains in registers at the widest vector width.
carnet_cc_binary(
    name = "peak_flops",
    srcs = ["peak_flops_main.cc"],
    deps = [
        "//core:flag_checks",
        "@absl",
        "@nlohmann_json",
    ],
)

# The driving DQN's steps/s by part (simulator, backbone pipeline, agent) on
# a random backbone; one JSON line.
carnet_cc_binary(
    name = "dqn_driving",
    srcs = ["dqn_driving_main.cc"],
    data = ["//envs:specs"],
    deps = [
        "//core:cpu_isa",
        "//core:process_memory",
        "//core:flag_checks",
        "//baselines/world_models:world_model",
        "//core:pt_file",
        "//core:torch_runtime",
        "//data:action_classes",
        "//data:model_input",
        "//envs:driving_env",
        "//envs:vehicle",
        "//models:architecture",
        "//models:carnet",
        "//models:fast_layers",
        "//models:state_dict",
        "//rl:dqn_agent",
        "//rl:driving_backbone",
        "//rl:observation_pipeline",
        "@absl",
        "@libtorch",
        "@nlohmann_json",
    ],
)

# Ours beside the PyTorch reference step in one sitting (one JSON line).
# One CARNet-128 pipeline at cpu shapes for fixed epochs: job-seconds per stage.
sh_binary(
    name = "pipeline",
    srcs = ["pipeline.sh"],
    data = [
        "//envs:record",
        "//train:run",
    ],
)

sh_binary(
    name = "train_step_vs_reference",
    srcs = ["train_step_vs_reference.sh"],
    data = [
        ":train_step",
        "//benchmarks/reference:train_step.py",
    ],
)

# Our first training step's loss against the reference's on the same weights
# and frames (benchmarks/reference/train_step.py --check); skips with a
# message when /usr/bin/python3 has no torch.
sh_test(
    name = "train_step_reference_check_test",
    size = "medium",
    srcs = ["train_step_reference_check_test.sh"],
    data = [
        ":train_step",
        "//benchmarks/reference:train_step.py",
    ],
    tags = ["isa"],
)

sh_test(
    name = "flags_test",
    size = "small",
    srcs = ["flags_test.sh"],
    data = [
        ":dqn",
        ":dqn_driving",
        ":env_step",
        ":loader",
        ":ms_ssim",
        ":peak_flops",
        ":train_step",
        "//core:expect_refusal.sh",
    ],
)

# benchmarks/sitting.sh: versions alternated in one sitting, the rest of the
# machine's work paused for it.
sh_test(
    name = "sitting_test",
    srcs = ["sitting_test.sh"],
    data = ["sitting.sh"],
)

# benchmarks/pipeline.sh: its flags, and one epoch per stage through
# --train (as an old build's binary is timed) giving each stage's figures.
sh_test(
    name = "pipeline_test",
    size = "small",
    srcs = ["pipeline_test.sh"],
    data = [
        ":pipeline",
        "//train:run",
    ],
)
