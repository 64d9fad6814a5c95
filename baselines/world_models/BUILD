load("//bazel:defs.bzl", "carnet_cc_library", "carnet_cc_test")

package(default_visibility = ["//visibility:public"])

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
        "@libtorch",
    ],
)
