load("//bazel:defs.bzl", "carnet_cc_binary")

carnet_cc_binary(
    name = "loader",
    srcs = ["loader_main.cc"],
    deps = [
        "//core:progress",
        "//data:dataset",
        "//data:loader",
        "//data:synthetic",
        "//data:windows",
        "@absl",
        "@nlohmann_json",
    ],
)
