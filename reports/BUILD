load("//bazel:defs.bzl", "carnet_cc_binary", "carnet_cc_library", "carnet_cc_test")

# Private by default; the targets other packages use say so.
package(default_visibility = ["//visibility:private"])

carnet_cc_library(
    name = "stats",
    srcs = ["stats.cc"],
    hdrs = ["stats.h"],
    deps = [
        "//core:seeding",
        "//core:status_macros",
        "@absl",
    ],
)

carnet_cc_test(
    name = "stats_test",
    srcs = ["stats_test.cc"],
    deps = [":stats"],
)

carnet_cc_library(
    name = "published",
    visibility = ["//visibility:public"],
    srcs = ["published.cc"],
    hdrs = ["published.h"],
    deps = [
        "//core:atomic_file",
        "//core:json_fields",
        "//core:status_macros",
        "@absl",
        "@nlohmann_json",
    ],
)

carnet_cc_test(
    name = "published_test",
    srcs = ["published_test.cc"],
    data = ["//reports/published"],
    deps = [":published"],
)

carnet_cc_library(
    name = "run_dir",
    visibility = ["//visibility:public"],
    srcs = ["run_dir.cc"],
    hdrs = ["run_dir.h"],
    deps = [
        "//core:atomic_file",
        "//core:status_macros",
        "//train:metrics_columns",
        "@absl",
        "@nlohmann_json",
    ],
)

# Also reads back what train/run_dir.cc writes (one metrics.csv contract).
carnet_cc_test(
    name = "run_dir_test",
    srcs = ["run_dir_test.cc"],
    deps = [
        "//core:testing",
        ":run_dir",
        "//core:atomic_file",
        "//train:metrics_columns",
        "//train:run_dir",
    ],
)

carnet_cc_library(
    name = "table_writer",
    srcs = ["table_writer.cc"],
    hdrs = ["table_writer.h"],
    deps = [
        ":published",
        ":stats",
        ":verdict",
        "//core:atomic_file",
        "//core:status_macros",
        "@absl",
    ],
)

carnet_cc_test(
    name = "table_writer_test",
    srcs = ["table_writer_test.cc"],
    data = ["//reports/published"],
    deps = [
        "//core:testing",
        ":table_writer",
        "//core:atomic_file",
    ],
)

carnet_cc_library(
    name = "figures",
    srcs = ["figures.cc"],
    hdrs = ["figures.h"],
    deps = [
        "//core:image_strip",
        ":run_dir",
        ":stats",
        "//core:atomic_file",
        "//core:status_macros",
        "@absl",
        "@opencv",
    ],
)

# Runs gnuplot (Debian gnuplot-nox, installed by ci/setup).
carnet_cc_test(
    name = "figures_test",
    srcs = ["figures_test.cc"],
    deps = [
        "//core:testing",
        ":figures",
        "//core:atomic_file",
        "@opencv",
    ],
)

carnet_cc_library(
    name = "experiment_record",
    visibility = ["//visibility:public"],
    srcs = ["experiment_record.cc"],
    hdrs = ["experiment_record.h"],
    deps = [
        "//core:json_fields",
        ":run_dir",
        ":table_writer",
        "//core:status_macros",
        "@absl",
        "@nlohmann_json",
    ],
)

carnet_cc_library(
    name = "claims_summary",
    srcs = ["claims_summary.cc"],
    hdrs = ["claims_summary.h"],
    deps = [
        ":stats",
        ":table_writer",
        ":verdict",
        "//core:status_macros",
        "@absl",
    ],
)

carnet_cc_test(
    name = "claims_summary_test",
    srcs = ["claims_summary_test.cc"],
    deps = [":claims_summary"],
)

# What each claim test can decide at the paper's effect, and the seeds it
# would need (an experiment README's and CLAIMS.md's power table).
carnet_cc_library(
    name = "power_plan",
    srcs = ["power_plan.cc"],
    hdrs = ["power_plan.h"],
    deps = [
        ":claims_summary",
        ":stats",
        ":table_writer",
        ":verdict",
        "@absl",
    ],
)

carnet_cc_test(
    name = "power_plan_test",
    srcs = ["power_plan_test.cc"],
    deps = [
        ":power_plan",
        ":stats",
    ],
)

# CLAIMS.md's first section: one line per claim of published.json.
carnet_cc_library(
    name = "claims_index",
    srcs = ["claims_index.cc"],
    hdrs = ["claims_index.h"],
    deps = [
        ":claims_summary",
        "//core:atomic_file",
        "//core:status_macros",
        "@absl",
    ],
)

carnet_cc_test(
    name = "claims_index_test",
    srcs = ["claims_index_test.cc"],
    deps = [
        "//core:testing",
        ":claims_index",
        "//core:atomic_file",
    ],
)

carnet_cc_library(
    name = "stage_ends",
    srcs = ["stage_ends.cc"],
    hdrs = ["stage_ends.h"],
    deps = [
        ":run_dir",
        "//core:status_macros",
        "//train:spec",
        "@absl",
        "@nlohmann_json",
    ],
)

carnet_cc_test(
    name = "stage_ends_test",
    srcs = ["stage_ends_test.cc"],
    deps = [
        ":run_dir",
        ":stage_ends",
        "//core:atomic_file",
        "//core:testing",
        "@absl",
        "@nlohmann_json",
    ],
)

# CLAIMS.md's figure: every claim on the paper's scale.
carnet_cc_library(
    name = "claims_figure",
    srcs = ["claims_figure.cc"],
    hdrs = ["claims_figure.h"],
    deps = [
        ":claims_index",
        ":claims_summary",
        ":figures",
        "@absl",
    ],
)

carnet_cc_test(
    name = "claims_figure_test",
    srcs = ["claims_figure_test.cc"],
    deps = [
        "//core:testing",
        ":claims_figure",
    ],
)

carnet_cc_library(
    name = "render_lib",
    visibility = ["//visibility:public"],
    srcs = ["render.cc"],
    hdrs = ["render.h"],
    deps = [
        ":claims_figure",
        ":claims_index",
        ":claims_summary",
        ":provenance_lib",
        ":experiment_record",
        ":figures",
        ":power_plan",
        ":published",
        ":run_dir",
        ":stage_ends",
        ":stats",
        ":table_writer",
        "//core:atomic_file",
        "//core:json_fields",
        "//core:status_macros",
        "@absl",
        "@nlohmann_json",
    ],
)

carnet_cc_test(
    name = "render_test",
    srcs = ["render_test.cc"],
    data = ["//reports/published"],
    deps = [
        "//core:testing",
        ":render_lib",
        "//core:atomic_file",
        "@nlohmann_json",
        "@opencv",
    ],
)

carnet_cc_binary(
    name = "render",
    srcs = ["render_main.cc"],
    data = ["//reports/published"],
    deps = [
        "//core:user_path",
        ":claims_index",
        ":power_plan",
        ":published",
        ":render_lib",
        "@absl",
    ],
)

carnet_cc_test(
    name = "experiment_record_test",
    srcs = ["experiment_record_test.cc"],
    deps = [":experiment_record"],
)

carnet_cc_library(
    name = "verdict",
    srcs = ["verdict.cc"],
    hdrs = ["verdict.h"],
    deps = [
        ":stats",
        "//core:status_macros",
        "@absl",
    ],
)

carnet_cc_test(
    name = "verdict_test",
    srcs = ["verdict_test.cc"],
    deps = [":verdict"],
)

carnet_cc_library(
    name = "provenance_lib",
    srcs = ["provenance.cc"],
    hdrs = ["provenance.h"],
    deps = [
        ":run_dir",
        "//core:build_stamp",
        "//core:status_macros",
        "@absl",
        "@nlohmann_json",
    ],
)

carnet_cc_test(
    name = "provenance_test",
    srcs = ["provenance_test.cc"],
    deps = [
        "//core:testing",
        ":provenance_lib",
        "//core:atomic_file",
    ],
)

# Used by publish_results.sh: refuses runs from several, dirty or unstamped builds.
carnet_cc_binary(
    name = "provenance",
    srcs = ["provenance_main.cc"],
    deps = [
        ":provenance_lib",
        "//core:user_path",
        "@absl",
    ],
)

# publish_results.sh's copy (checkpoints left out, READING.md files kept).
sh_test(
    name = "publish_results_test",
    size = "small",
    srcs = ["publish_results_test.sh"],
    data = ["publish_results.sh"],
)

# Where a suite's time went, from its run records and sittings.jsonl.
carnet_cc_library(
    name = "suite_time_lib",
    visibility = ["//experiments:__pkg__"],  # the runner's ETA
    srcs = ["suite_time.cc"],
    hdrs = ["suite_time.h"],
    deps = [
        ":experiment_record",
        ":run_dir",
        "//core:atomic_file",
        "//core:status_macros",
        "@absl",
        "@nlohmann_json",
    ],
)

carnet_cc_test(
    name = "suite_time_test",
    srcs = ["suite_time_test.cc"],
    deps = [
        ":suite_time_lib",
        "//core:atomic_file",
        "//core:testing",
        "@absl",
    ],
)

#   bazel run //reports:suite_time -- --tree=reports/results/cpu
carnet_cc_binary(
    name = "suite_time",
    srcs = ["suite_time_main.cc"],
    deps = [
        ":suite_time_lib",
        "//core:user_path",
        "@absl",
    ],
)
