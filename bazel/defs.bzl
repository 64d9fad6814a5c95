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

def carnet_fuzz_target(name, srcs, deps = [], iterations = 300, size = "medium", tags = [], ci_asan = True, **kwargs):
    """A fuzz target of a reader of outside input (core/fuzzing.h).

    `name` is the binary (`bazel run --config=asan //pkg:name -- --seconds=600`);
    `name_test` runs its seeds, the inputs of `fuzz_corpus/<name>/` (those
    that once found a bug) and `iterations` mutated inputs, tagged "fuzz".
    ci/fuzz runs the fuzz tests again under --config=asan, except those with
    ci_asan = False (tagged "no_ci_asan"): targets whose dependencies would
    make CI compile most of the tree a second time with sanitizers.
    """
    if not ci_asan:
        tags = tags + ["no_ci_asan"]
    carnet_cc_binary(
        name = name,
        testonly = True,
        srcs = srcs,
        deps = deps + ["//core:fuzzing"],
        **kwargs
    )
    corpus = native.glob(["fuzz_corpus/%s/*" % name])
    args = ["$(location :%s)" % name, "--iterations=%d" % iterations]
    if corpus:
        args.append("--corpus=%s/fuzz_corpus/%s" % (native.package_name(), name))
    native.sh_test(
        name = name + "_test",
        srcs = ["//bazel:run_args.sh"],
        args = args,
        data = [":" + name] + corpus,
        size = size,
        tags = tags + ["fuzz"],
    )
