# Project build macros (defs.bzl) and the precompiled headers they give to
# every C++ target (precompiled_header.bzl).

load("@libtorch//:pch.bzl", "TORCH_PCH_INCLUDE_ROOT")
load(":defs.bzl", "CARNET_COPTS", "carnet_cc_test")
load(":precompiled_header.bzl", "precompiled_header")

exports_files(["fuzz_test.sh"])

# --config=fuzz (.bazelrc): fuzz targets link libFuzzer (carnet_fuzz_target).
config_setting(
    name = "libfuzzer",
    define_values = {"carnet_fuzz": "libfuzzer"},
    visibility = ["//visibility:public"],
)

# What most translation units parse besides LibTorch (the 20-odd headers
# included most often, measured with clang's -ftime-trace): abseil's
# status and string headers and nlohmann/json, from /usr/include, where the
# Debian packages behind @absl and @nlohmann_json put them.
_COMMON_HEADERS = ["/usr/include/" + h for h in [
    "absl/status/status.h",
    "absl/status/statusor.h",
    "absl/strings/match.h",
    "absl/strings/str_cat.h",
    "absl/strings/str_format.h",
    "absl/strings/str_join.h",
    "absl/strings/str_split.h",
    "nlohmann/json.hpp",
]]

# For the targets without LibTorch that use abseil or nlohmann/json.
precompiled_header(
    name = "base_pch",
    also = _COMMON_HEADERS[1:],
    copts = CARNET_COPTS,
    header = _COMMON_HEADERS[0],
    visibility = ["//visibility:public"],
    deps = [
        "@absl",
        "@nlohmann_json",
    ],
)

# LibTorch and the common headers, for the targets that use LibTorch. Only
# where LibTorch's headers are in a system include dir (Debian's): see
# TORCH_PCH_INCLUDE_ROOT in third_party/system_libs.bzl.
precompiled_header(
    name = "torch_pch",
    also = _COMMON_HEADERS,
    copts = CARNET_COPTS,
    header = TORCH_PCH_INCLUDE_ROOT + "/torch/csrc/api/include/torch/torch.h",
    system_includes = [TORCH_PCH_INCLUDE_ROOT + "/torch/csrc/api/include"],
    visibility = ["//visibility:public"],
    deps = [
        "@absl",
        "@libtorch",
        "@nlohmann_json",
    ],
) if TORCH_PCH_INCLUDE_ROOT else None

# Both PCHs reach the compiles they are for: these files use LibTorch,
# abseil and nlohmann/json without including them.
carnet_cc_test(
    name = "torch_pch_test",
    srcs = ["torch_pch_test.cc"],
    deps = [
        "@absl",
        "@libtorch",
        "@nlohmann_json",
    ],
) if TORCH_PCH_INCLUDE_ROOT else None

carnet_cc_test(
    name = "base_pch_test",
    srcs = ["base_pch_test.cc"],
    deps = [
        "@absl",
        "@nlohmann_json",
    ],
)
