load("//bazel:defs.bzl", "carnet_cc_binary", "carnet_cc_library", "carnet_cc_test", "carnet_fuzz_target")

# Private by default; the targets other packages use say so.
package(default_visibility = ["//visibility:private"])

carnet_cc_library(
    name = "status_macros",
    visibility = ["//visibility:public"],
    hdrs = ["status_macros.h"],
    deps = ["@absl"],
)

carnet_cc_test(
    name = "status_macros_test",
    srcs = ["status_macros_test.cc"],
    deps = [":status_macros"],
)

carnet_cc_library(
    name = "atomic_file",
    visibility = ["//visibility:public"],
    srcs = ["atomic_file.cc"],
    hdrs = ["atomic_file.h"],
    deps = [
        ":status_macros",
        "@absl",
    ],
)

carnet_cc_test(
    name = "atomic_file_test",
    srcs = ["atomic_file_test.cc"],
    deps = [":testing", ":atomic_file"],
)

# Relative command-line paths under `bazel run`.
carnet_cc_library(
    name = "user_path",
    visibility = ["//visibility:public"],
    srcs = ["user_path.cc"],
    hdrs = ["user_path.h"],
)

carnet_cc_test(
    name = "user_path_test",
    srcs = ["user_path_test.cc"],
    deps = [":user_path"],
)

# SIGTERM as a flag polled at step boundaries, and the exit status that asks
# to be run again.
carnet_cc_library(
    name = "stop_signal",
    visibility = ["//visibility:public"],
    srcs = ["stop_signal.cc"],
    hdrs = ["stop_signal.h"],
)

carnet_cc_test(
    name = "stop_signal_test",
    srcs = ["stop_signal_test.cc"],
    deps = [":stop_signal"],
)

# Range checks for command-line flags (out of range is an error).
carnet_cc_library(
    name = "flag_checks",
    visibility = ["//visibility:public"],
    srcs = ["flag_checks.cc"],
    hdrs = ["flag_checks.h"],
    deps = ["@absl"],
)

carnet_cc_test(
    name = "flag_checks_test",
    srcs = ["flag_checks_test.cc"],
    deps = [":flag_checks"],
)

# The tolerances against the reference fixtures (one table for tests and tools).
carnet_cc_library(
    name = "golden_tolerance",
    visibility = ["//visibility:public"],
    hdrs = ["golden_tolerance.h"],
)

# The instruction-set cap of the project's own kernel variants.
carnet_cc_library(
    name = "cpu_isa",
    visibility = ["//visibility:public"],
    srcs = ["cpu_isa.cc"],
    # A begin header and the end header bracket a kernel's AVX2 or AVX-512
    # variant (no include guards).
    hdrs = [
        "avx2_functions_begin.h",
        "avx512_functions_begin.h",
        "cpu_isa.h",
        "target_functions_end.h",
    ],
    deps = ["@absl"],
)

carnet_cc_test(
    name = "cpu_isa_test",
    srcs = ["cpu_isa_test.cc"],
    tags = ["isa"],
    deps = [":cpu_isa"],
)

carnet_cc_library(
    name = "seeding",
    visibility = ["//visibility:public"],
    srcs = ["seeding.cc"],
    hdrs = ["seeding.h"],
)

carnet_cc_test(
    name = "seeding_test",
    srcs = ["seeding_test.cc"],
    deps = [":seeding"],
)

carnet_cc_library(
    name = "progress",
    visibility = ["//visibility:public"],
    srcs = ["progress.cc"],
    hdrs = ["progress.h"],
    deps = ["@absl"],
)

carnet_cc_test(
    name = "progress_test",
    srcs = ["progress_test.cc"],
    deps = [
        ":progress",
        "@absl",
    ],
)

carnet_cc_library(
    name = "process_memory",
    visibility = ["//visibility:public"],
    srcs = ["process_memory.cc"],
    hdrs = ["process_memory.h"],
)

# CPU time, wall time and the machine's load, for run records.
carnet_cc_library(
    name = "process_time",
    visibility = ["//visibility:public"],
    srcs = ["process_time.cc"],
    hdrs = ["process_time.h"],
)

carnet_cc_test(
    name = "process_time_test",
    srcs = ["process_time_test.cc"],
    deps = [":process_time"],
)

carnet_cc_test(
    name = "process_memory_test",
    size = "small",
    srcs = ["process_memory_test.cc"],
    deps = [":process_memory"],
)

carnet_cc_library(
    name = "torch_runtime",
    visibility = ["//visibility:public"],
    srcs = ["torch_runtime.cc"],
    hdrs = ["torch_runtime.h"],
    deps = ["@libtorch"],
)

carnet_cc_test(
    name = "torch_runtime_test",
    srcs = ["torch_runtime_test.cc"],
    deps = [
        ":torch_runtime",
        "@libtorch",
        "@libtorch//:linked_blas",
    ],
)

carnet_cc_library(
    name = "pt_file",
    visibility = ["//visibility:public"],
    srcs = ["pt_file.cc"],
    hdrs = ["pt_file.h"],
    deps = [
        ":atomic_file",
        ":status_macros",
        "@absl",
        "@libtorch",
    ],
)

carnet_cc_test(
    name = "pt_file_test",
    srcs = ["pt_file_test.cc"],
    data = ["//testdata/golden"],
    deps = [
        ":testing",
        ":pt_file",
        "@libtorch",
    ],
)

# The build stamp (commit + dirty flag) of a binary; see build_stamp.h.
carnet_cc_library(
    name = "build_stamp",
    visibility = ["//visibility:public"],
    srcs = ["build_stamp.cc"],
    hdrs = ["build_stamp.h"],
)

carnet_cc_test(
    name = "build_stamp_test",
    srcs = ["build_stamp_test.cc"],
    deps = [
        ":build_stamp",
        ":build_stamp_linked",
    ],
)

# stamp = 1: reads bazel-out/stable-status.txt, and reruns only when its
# STABLE_ keys change (a new commit, or the tree turning dirty or clean).
genrule(
    name = "build_stamp_cc",
    outs = ["build_stamp_linked.cc"],
    cmd = "$(location write_build_stamp.sh) bazel-out/stable-status.txt > $@",
    stamp = 1,
    tools = ["write_build_stamp.sh"],
)

# Link into a binary (deps) to stamp it. Only the binaries that train do, so
# a commit relinks them alone.
carnet_cc_library(
    name = "build_stamp_linked",
    visibility = ["//visibility:public"],
    srcs = [":build_stamp_cc"],
    alwayslink = 1,
    deps = [":build_stamp"],
)

# The one image-strip writer (samples, evaluation episodes, dreams, figures).
carnet_cc_library(
    name = "image_strip",
    visibility = ["//visibility:public"],
    srcs = ["image_strip.cc"],
    hdrs = ["image_strip.h"],
    deps = [
        ":atomic_file",
        ":status_macros",
        "@absl",
        "@libtorch",
        "@opencv",
    ],
)

carnet_cc_test(
    name = "image_strip_test",
    srcs = ["image_strip_test.cc"],
    deps = [
        ":atomic_file",
        ":image_strip",
        ":testing",
        "@libtorch",
        "@opencv",
    ],
)

# The strict JSON object reader (unknown keys and wrong types name the key path).
carnet_cc_library(
    name = "json_fields",
    visibility = ["//visibility:public"],
    srcs = ["json_fields.cc"],
    hdrs = ["json_fields.h"],
    deps = [
        "@absl",
        "@nlohmann_json",
    ],
)

carnet_cc_test(
    name = "json_fields_test",
    srcs = ["json_fields_test.cc"],
    deps = [":json_fields"],
)

# Test helpers: a temp dir under TEST_TMPDIR, a guard failing on MuJoCo warnings.
carnet_cc_library(
    name = "testing",
    visibility = ["//visibility:public"],
    testonly = True,
    srcs = ["testing.cc"],
    hdrs = ["testing.h"],
    deps = [
        "@gtest",
        "@mujoco",
    ],
)

carnet_cc_test(
    name = "testing_test",
    srcs = ["testing_test.cc"],
    deps = [
        ":testing",
        "@mujoco",
    ],
)

# The flag tests' shell helper (tools/binary_flags_test.sh, benchmarks/flags_test.sh).
exports_files(["expect_refusal.sh"])

# What every carnet_fuzz_target links (core/fuzz_target.h): libFuzzer's entry
# points over bundles of files, the bundle mutator, the seeds.
carnet_cc_library(
    name = "fuzz_target",
    visibility = ["//visibility:public"],
    testonly = True,
    srcs = ["fuzz_target.cc"],
    hdrs = ["fuzz_target.h"],
    deps = [
        ":atomic_file",
        "@absl",
        "@nlohmann_json",
    ],
)

carnet_cc_test(
    name = "fuzz_target_test",
    srcs = ["fuzz_target_test.cc"],
    deps = [
        ":fuzz_target",
        ":testing",
        "@absl",
        "@nlohmann_json",
    ],
)

# The main() of a fuzz target outside --config=fuzz: replays its inputs once.
carnet_cc_library(
    name = "fuzz_replay_main",
    visibility = ["//visibility:public"],
    testonly = True,
    srcs = ["fuzz_replay_main.cc"],
    deps = [
        ":atomic_file",
        "@absl",
    ],
)

carnet_fuzz_target(
    name = "pt_file_fuzz",
    srcs = ["pt_file_fuzz.cc"],
    deps = [
        ":atomic_file",
        ":pt_file",
        "@absl",
        "@libtorch",
    ],
    dict = "pt_file_fuzz.dict",
    runs = 3000,
)
