"""Build macros for every carnet-bench target: copts, warnings and test deps in one place."""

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

def carnet_cc_library(name, copts = [], **kwargs):
    native.cc_library(name = name, copts = CARNET_COPTS + copts, **kwargs)

def carnet_cc_binary(name, copts = [], **kwargs):
    native.cc_binary(name = name, copts = CARNET_COPTS + copts, **kwargs)

def carnet_cc_test(name, deps = [], copts = [], size = "small", **kwargs):
    """A GoogleTest test (gtest_main linked in).

    Tests that need a CUDA device must be named *_cuda_test and tagged
    "cuda"; CI filters them out with --test_tag_filters=-cuda.
    """
    native.cc_test(
        name = name,
        copts = CARNET_COPTS + copts,
        deps = deps + _TEST_DEPS,
        size = size,
        **kwargs
    )
