"""Build macros for every carnet-bench target: copts, warnings and test deps in one place."""

load("@libtorch//:pch.bzl", "TORCH_PCH_INCLUDE_ROOT")

# Warnings are errors in project code only; third-party headers come in
# through -isystem (cc_library `includes`) and stay quiet.
CARNET_COPTS = [
    "-Wall",
    "-Wextra",
    "-Werror",
    "-Wno-unused-parameter",
    "-Wno-sign-compare",
]

_TEST_DEPS = ["@gtest"]

# Precompiled headers (precompiled_header.bzl, bazel/BUILD): a target that
# depends on @libtorch compiles its sources with //bazel:torch_pch (LibTorch,
# abseil's status and strings, nlohmann/json), 3-5x faster than parsing
# torch's headers again in every file; one that depends on @absl or
# @nlohmann_json but not LibTorch gets //bazel:base_pch (the same without
# LibTorch, 20-30% off a typical TU). Loading the torch PCH costs about
# 1.5 s, so targets without LibTorch never get it, nor does a LibTorch
# outside the system include dirs (TORCH_PCH_INCLUDE_ROOT empty).
# `torch_pch = True` gives it to a target whose sources see LibTorch only
# through the headers of its deps (e.g. train/stage.h's at::Tensor and
# torch::nn::Module), which would otherwise parse torch without it.
def _pch(name):
    return ["//bazel:" + name], ["-include-pch", "$(BINDIR)/bazel/%s.pch" % name]

def _with_pch(deps, copts, torch_pch):
    if torch_pch == None:
        torch_pch = "@libtorch" in deps
    pch_deps, pch_copts = [], []
    if torch_pch and TORCH_PCH_INCLUDE_ROOT:
        pch_deps, pch_copts = _pch("torch_pch")
    elif "@absl" in deps or "@nlohmann_json" in deps:
        pch_deps, pch_copts = _pch("base_pch")
    return deps + pch_deps, copts + pch_copts

def carnet_cc_library(name, deps = [], copts = [], torch_pch = None, **kwargs):
    deps, copts = _with_pch(deps, CARNET_COPTS + copts, torch_pch)
    native.cc_library(name = name, deps = deps, copts = copts, **kwargs)

def carnet_cc_binary(name, deps = [], copts = [], torch_pch = None, **kwargs):
    deps, copts = _with_pch(deps, CARNET_COPTS + copts, torch_pch)
    native.cc_binary(name = name, deps = deps, copts = copts, **kwargs)

def carnet_cc_test(name, deps = [], copts = [], size = "small", data = [], tags = [], torch_pch = None, **kwargs):
    """A GoogleTest test (gtest_main linked in).

    Tests that need a CUDA device must be named *_cuda_test and tagged
    "cuda"; CI filters them out with --test_tag_filters=-cuda.

    Tests whose float32 results depend on the CPU's instruction set (those
    reading the golden fixtures get it automatically; tests comparing two
    float32 formulations add it by hand) are tagged "isa": ci/isa_caps runs
    them again as machines with lower instruction sets would.
    """
    if "//testdata/golden" in data and "isa" not in tags:
        tags = tags + ["isa"]
    deps, copts = _with_pch(deps + _TEST_DEPS, CARNET_COPTS + copts, torch_pch)
    native.cc_test(
        name = name,
        copts = copts,
        deps = deps,
        size = size,
        data = data,
        tags = tags,
        **kwargs
    )

def carnet_fuzz_target(name, srcs, deps = [], runs = 1000, dict = None, timeout_s = 10, size = "medium", tags = [], ci_fuzz = True, torch_pch = None, **kwargs):
    """A libFuzzer target of a reader of outside input (core/fuzz_target.h).

    `name` is the binary: libFuzzer's under --config=fuzz (linked with
    -fsanitize=fuzzer), else core/fuzz_replay_main.cc, which runs each input
    it is given once. `name_test` (tag "fuzz") replays the seeds the binary
    builds and `fuzz_corpus/<name>/` (inputs that once found a bug), then,
    under --config=fuzz, runs `runs` libFuzzer inputs (or
    $CARNET_FUZZ_SECONDS seconds, ci/fuzz) with the dictionary `dict` and
    `timeout_s` seconds an input. ci_fuzz = False (tag "no_ci_fuzz") keeps a
    target out of ci/fuzz's default set: one whose dependencies would make CI
    compile most of the tree a second time with sanitizers.
    """
    if not ci_fuzz:
        tags = tags + ["no_ci_fuzz"]
    deps, copts = _with_pch(deps + ["//core:fuzz_target"], CARNET_COPTS, torch_pch)
    native.cc_binary(
        name = name,
        testonly = True,
        srcs = srcs,
        copts = copts,
        deps = deps + select({
            "//bazel:libfuzzer": [],
            "//conditions:default": ["//core:fuzz_replay_main"],
        }),
        linkopts = select({
            "//bazel:libfuzzer": ["-fsanitize=fuzzer"],
            "//conditions:default": [],
        }),
        **kwargs
    )
    corpus = native.glob(["fuzz_corpus/%s/*" % name])
    args = [
        "--binary=$(location :%s)" % name,
        "--runs=%d" % runs,
        "--timeout_s=%d" % timeout_s,
        "--lsan_suppressions=$(location //ci/sanitizers:lsan.supp)",
    ]
    data = [":" + name, "//ci/sanitizers:lsan.supp"] + corpus
    if dict:
        args.append("--dict=$(location %s)" % dict)
        data.append(dict)
    if corpus:
        args.append("--corpus=%s/fuzz_corpus/%s" % (native.package_name(), name))
    native.sh_test(
        name = name + "_test",
        srcs = ["//bazel:fuzz_test.sh"],
        args = args,
        data = data,
        size = size,
        tags = tags + ["fuzz"],
    )
