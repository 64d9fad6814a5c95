load("//bazel:defs.bzl", "carnet_cc_binary", "carnet_cc_library", "carnet_cc_test")

# Private by default; the targets other packages use say so.
package(default_visibility = ["//visibility:private"])

carnet_cc_library(
    name = "mdn_rnn",
    srcs = ["mdn_rnn.cc"],
    hdrs = ["mdn_rnn.h"],
    deps = ["@libtorch"],
)

carnet_cc_test(
    name = "mdn_rnn_test",
    srcs = ["mdn_rnn_test.cc"],
    deps = [
        ":mdn_rnn",
        "//core:torch_runtime",
        "@libtorch",
    ],
)

# The VAE: models::Autoencoder + mu / log-sigma heads, its loss.
carnet_cc_library(
    name = "vae",
    visibility = ["//visibility:public"],
    srcs = ["vae.cc"],
    hdrs = ["vae.h"],
    deps = [
        "//losses:ms_ssim",
        "//models:architecture",
        "//models:autoencoder",
        "@libtorch",
    ],
)

carnet_cc_test(
    name = "vae_test",
    srcs = ["vae_test.cc"],
    deps = [
        ":testing",
        ":vae",
        "//core:torch_runtime",
        "//models:state_dict",
        "@libtorch",
    ],
)

carnet_cc_library(
    name = "testing",
    testonly = True,
    srcs = ["testing.cc"],
    hdrs = ["testing.h"],
    deps = [
        "//models:architecture",
        "@libtorch",
    ],
)

# VAE + MDN-RNN + controller, and each stage's per-batch loss.
carnet_cc_library(
    name = "world_model",
    visibility = ["//visibility:public"],
    srcs = ["world_model.cc"],
    hdrs = ["world_model.h"],
    deps = [
        "//models:freeze",
        ":mdn_rnn",
        ":vae",
        "//core:status_macros",
        "//models:architecture",
        "//models:controller",
        "@absl",
        "@libtorch",
    ],
)

carnet_cc_test(
    name = "world_model_test",
    srcs = ["world_model_test.cc"],
    deps = [
        "//models:freeze",
        ":testing",
        ":world_model",
        "//core:torch_runtime",
        "//models:state_dict",
        "@libtorch",
    ],
)

# World Models' open-loop dream rollout (CARNet's is //models:dream).
carnet_cc_library(
    name = "dream_rollout",
    visibility = ["//visibility:public"],
    srcs = ["dream.cc"],
    hdrs = ["dream.h"],
    deps = [
        ":world_model",
        "//models:dream",
        "@absl",
        "@libtorch",
    ],
)

carnet_cc_test(
    name = "dream_test",
    srcs = ["dream_test.cc"],
    deps = [
        ":dream_rollout",
        ":testing",
        "@libtorch",
    ],
)

carnet_cc_binary(
    name = "dream",
    visibility = ["//visibility:public"],
    srcs = ["dream_main.cc"],
    deps = [
        "//core:flag_checks",
        "//core:user_path",
        ":dream_rollout",
        "//core:image_strip",
        "//core:seeding",
        "//core:status_macros",
        "//models:architecture",
        "//models:carnet",
        "//models:dream",
        "//models:state_dict",
        "@absl",
        "@libtorch",
        "@opencv",
    ],
)

# The baseline's rows for //tools:param_count and the CARNet / WM ratio.
carnet_cc_library(
    name = "param_rows",
    visibility = ["//visibility:public"],
    srcs = ["param_rows.cc"],
    hdrs = ["param_rows.h"],
    deps = [
        ":world_model",
        "//models:architecture",
        "//models:carnet",
        "//models:controller",
        "//models:param_table",
        "//models:state_dict",
        "@absl",
        "@libtorch",
    ],
)

carnet_cc_test(
    name = "param_rows_test",
    srcs = ["param_rows_test.cc"],
    deps = [
        ":param_rows",
        "//models:state_dict",
        "@libtorch",
    ],
)
