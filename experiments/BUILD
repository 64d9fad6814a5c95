load("//bazel:defs.bzl", "carnet_cc_binary", "carnet_cc_library", "carnet_cc_test", "carnet_fuzz_target")

# Private by default; the targets other packages use say so.
package(default_visibility = ["//visibility:private"])

# One spec per paper experiment; planner_test plans every profile of each.
filegroup(
    name = "specs",
    visibility = ["//visibility:public"],
    srcs = glob(["specs/*.json"]),
)

carnet_cc_library(
    name = "planner",
    srcs = ["planner.cc"],
    hdrs = ["planner.h"],
    deps = [
        "//core:atomic_file",
        "//core:seeding",
        "//core:status_macros",
        "//reports:experiment_record",
        "//core:json_fields",
        "//reports:run_dir",
        "//train:spec",
        "//train:stage_store",
        "@absl",
        "@nlohmann_json",
        "@xxhash",
    ],
)

carnet_cc_test(
    name = "planner_test",
    srcs = ["planner_test.cc"],
    data = [
        ":specs",
        "//reports/published",
    ],
    deps = [
        ":planner",
        "//core:seeding",
        "//reports:published",
        "//train:spec",
        "@nlohmann_json",
    ],
)

carnet_cc_library(
    name = "runner_lib",
    srcs = ["runner.cc"],
    hdrs = ["runner.h"],
    deps = [
        ":planner",
        ":slurm_scripts",
        "//core:atomic_file",
        "//core:process_time",
        "//core:progress",
        "//core:status_macros",
        "//reports:experiment_record",
        "//reports:run_dir",
        "//reports:suite_time_lib",
        "@absl",
        "@nlohmann_json",
    ],
)

# The sbatch scripts of --launcher=slurm, as text (no cluster needed).
carnet_cc_library(
    name = "slurm_scripts",
    srcs = ["slurm_scripts.cc"],
    hdrs = ["slurm_scripts.h"],
    deps = [
        "//core:stop_signal",
        "@absl",
    ],
)

carnet_cc_test(
    name = "slurm_scripts_test",
    srcs = ["slurm_scripts_test.cc"],
    deps = [":slurm_scripts"],
)

# The cluster side of --launcher=slurm: staging, sinfo/squeue/scontrol, status.
carnet_cc_library(
    name = "slurm_launcher",
    srcs = ["slurm_launcher.cc"],
    hdrs = ["slurm_launcher.h"],
    deps = [
        ":planner",
        ":runner_lib",
        ":slurm_scripts",
        "//core:atomic_file",
        "//core:status_macros",
        "//reports:published",
        "//reports:run_dir",
        "@absl",
        "@nlohmann_json",
        "@xxhash",
    ],
)

carnet_cc_test(
    name = "slurm_launcher_test",
    srcs = ["slurm_launcher_test.cc"],
    deps = [
        "//core:testing",
        ":slurm_launcher",
        "//core:atomic_file",
    ],
)

carnet_cc_binary(
    name = "runner",
    visibility = ["//visibility:public"],
    srcs = ["runner_main.cc"],
    data = [
        ":specs",
        "//data:make_synthetic",
        "//envs:record",
        "//rl:train_dqn",
        "//train:run",
        "//reports/published",
    ],
    deps = [
        "//core:flag_checks",
        ":planner",
        ":runner_lib",
        ":slurm_launcher",
        ":slurm_scripts",
        "//core:atomic_file",
        "//core:build_stamp",
        "//core:build_stamp_linked",
        "//reports:published",
        "//reports:render_lib",
        "@absl",
    ],
)

carnet_cc_test(
    name = "runner_test",
    srcs = ["runner_test.cc"],
    deps = [
        "//core:testing",
        ":runner_lib",
        "//core:atomic_file",
        "@absl",
    ],
)

# The runner end to end with the real training engine on its toy stages and a
# synthetic dataset: plan, build data, train 2 variants x 2 seeds, render;
# then a rerun reuses every run and reproduces the tables byte for byte.
sh_test(
    name = "runner_e2e_test",
    size = "medium",
    srcs = ["runner_e2e_test.sh"],
    data = [
        "testdata/toy_experiment.json",
        ":runner",
    ],
)

# --suite on two toy experiments sharing a run and a stage: each distinct
# stage trained once, the same numbers in both, --no_reuse byte-identical.
sh_test(
    name = "suite_e2e_test",
    size = "medium",
    srcs = ["suite_e2e_test.sh"],
    data = [
        ":runner",
        ":suite_testdata",
    ],
)

filegroup(
    name = "suite_testdata",
    srcs = glob(["testdata/suite/*.json"]),
)

# --launcher=slurm on a running cluster (ci/slurm_up; .ci/run starts one).
# Without a cluster that answers they print SKIP and pass. "local": the jobs
# run outside any sandbox and write into the test's directory; "exclusive":
# the cluster's 2 CPUs are the machine's.
SLURM_TEST_TAGS = [
    "exclusive",
    "local",
    "slurm",
]

# imitation_sim at smoke (1 seed) through Slurm and locally: same tables.
sh_test(
    name = "slurm_imitation_test",
    size = "large",
    srcs = ["slurm_imitation_test.sh"],
    data = [":runner"],
    tags = SLURM_TEST_TAGS,
)

# Toy runs through Slurm: a cancelled array task, the rerun submitting only
# it, a SIGTERM'd task requeued and resumed to the same result.json.
sh_test(
    name = "slurm_e2e_test",
    size = "large",
    srcs = ["slurm_e2e_test.sh"],
    data = [
        "testdata/toy_slurm_experiment.json",
        ":runner",
    ],
    tags = SLURM_TEST_TAGS,
)

# `bazel run //experiments:<name> -- --profile=smoke|cpu|paper [--out=DIR]
#  [--seeds=N] [--jobs=N] [--dataset=DIR]`: one target per experiment spec
# (specs/<name>.json; those starting with '_' are includes), so that adding
# an experiment is adding its spec file (ci/check_experiment_list shows it).
[sh_binary(
    name = spec[len("specs/"):-len(".json")],
    srcs = ["run_experiment.sh"],
    args = ["--experiment=" + spec[len("specs/"):-len(".json")]],
    data = [":runner"],
) for spec in glob(
    ["specs/*.json"],
    exclude = ["specs/_*"],
)]

# `bazel run //experiments:suite -- --profile=smoke|cpu|paper [--out=DIR]
#  [--jobs=N] [--no_reuse] [--plan_only]`: every experiment above and params
# as one graph (shared stages trained once), one progress line, CLAIMS.md.
# The runner reads the experiments from its specs directory (ExperimentNamesIn).
sh_binary(
    name = "suite",
    srcs = ["run_experiment.sh"],
    args = ["--suite"],
    data = [
        ":runner",
        "//tools:param_count",
    ],
)

# `bazel run //experiments:status -- --experiment=NAME [--profile=P] [--out=DIR]`:
# each run's state (finished / running / pending / failed / new), one table.
sh_binary(
    name = "status",
    srcs = ["run_experiment.sh"],
    args = ["--status"],
    data = [":runner"],
)

# The parameter table trains nothing: it runs //tools:param_count.
sh_binary(
    name = "params",
    srcs = ["params.sh"],
    data = ["//tools:param_count"],
)

# libFuzzer target of the spec readers (core/fuzz_target.h): experiment specs and the
# run specs they plan, and run specs as //train:run reads them.
carnet_fuzz_target(
    name = "spec_fuzz",
    torch_pch = True,  # sees LibTorch through its deps' headers
    srcs = ["spec_fuzz.cc"],
    data = [":specs"],
    deps = [
        ":planner",
        "//train:builtin_stages",
        "//core:atomic_file",
        "//train:spec",
        "@absl",
    ],
    dict = "spec_fuzz.dict",
    # Planning a mutated spec for three profiles and parsing every run it
    # plans costs 13-33 ms an input here: 600 keep this test short.
    runs = 600,
    # Planning every profile and parsing every planned run copies JSON
    # thousands of times: under AddressSanitizer's allocator an input that
    # takes 0.7 s takes 15 s (fuzz_corpus/spec_fuzz/many_runs_slow_under_asan).
    timeout_s = 60,
    # Its deps are the trainer's stages (most of the tree, LibTorch models):
    # under --config=fuzz in `bazel test --config=fuzz //...` and
    # `ci/fuzz //experiments:spec_fuzz`, not in CI's default fuzz pass.
    ci_fuzz = False,
)
