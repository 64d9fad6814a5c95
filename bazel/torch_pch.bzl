"""LibTorch as a precompiled header, built with the exact flags of the C++ compile actions.

A translation unit that includes LibTorch spends most of its 20-30 s in the
front end, parsing and instantiating torch's templates (measured in
reports/results/benchmarks/cold_ci.md). Clang can precompile a header with
its template instantiations (-fpch-instantiate-templates), which gcc's .gch
cannot: such a TU then compiles in 5-8 s. carnet_cc_* (defs.bzl) adds this
PCH to every target that depends on @libtorch directly.

A PCH is only accepted by a compile with the same compiler, language and
code-generation options, so this rule asks the C++ toolchain for the command
line of an ordinary C++ compile (features of the compilation mode, --copt,
--cxxopt, the project's CARNET_COPTS, PIC as --force_pic makes every object)
rather than repeating flags: a new --copt or config (e.g. --config=asan)
rebuilds the PCH with it.

A PCH records the absolute path of every header it read, and a compile that
uses it must see those files at those paths (clang checks their sizes, and
matches `#pragma once` by file identity). Paths inside a Bazel sandbox differ
from action to action, so the PCH is compiled from the headers' real
location (TORCH_PCH_INCLUDE_ROOT of @libtorch, e.g. /usr/include): the
dependents include the same files through @libtorch's symlinks, which clang
recognises as the same files.
"""

load("@bazel_tools//tools/build_defs/cc:action_names.bzl", "ACTION_NAMES")
load("@bazel_tools//tools/cpp:toolchain_utils.bzl", "find_cpp_toolchain")

def _torch_pch_impl(ctx):
    cc_toolchain = find_cpp_toolchain(ctx)
    if cc_toolchain.compiler != "clang":
        fail("torch_pch: the C++ toolchain's compiler is %r; precompiled LibTorch needs clang (.bazelrc sets --repo_env=CC=clang)" % cc_toolchain.compiler)
    root = ctx.attr.include_root
    features = cc_common.configure_features(
        ctx = ctx,
        cc_toolchain = cc_toolchain,
        requested_features = ctx.features + ["pic"],
        unsupported_features = ctx.disabled_features,
    )
    deps = cc_common.merge_cc_infos(cc_infos = [d[CcInfo] for d in ctx.attr.deps]).compilation_context
    pch = ctx.actions.declare_file(ctx.label.name + ".pch")
    variables = cc_common.create_compile_variables(
        cc_toolchain = cc_toolchain,
        feature_configuration = features,
        source_file = root + "/torch/csrc/api/include/torch/torch.h",
        output_file = pch.path,
        user_compile_flags = ctx.fragments.cpp.copts + ctx.fragments.cpp.cxxopts + ctx.attr.copts,
        # <ATen/...>, <c10/...> from `root` itself, a default system dir
        # searched last, as the dependents' own -isystem finds them first.
        system_include_directories = depset([root + "/torch/csrc/api/include"]),
        preprocessor_defines = deps.defines,
        use_pic = True,
    )
    command_line = cc_common.get_memory_inefficient_command_line(
        feature_configuration = features,
        action_name = ACTION_NAMES.cpp_compile,
        variables = variables,
    )
    compiler = cc_common.get_tool_for_action(feature_configuration = features, action_name = ACTION_NAMES.cpp_compile)
    ctx.actions.run(
        executable = compiler,
        # -x before the source: the header is compiled as a C++ header, i.e.
        # to a PCH; no timestamps in it (a sandbox or a fresh install may show
        # other mtimes for the same headers; clang still checks their sizes).
        arguments = ["-x", "c++-header", "-fpch-instantiate-templates", "-Xclang", "-fno-pch-timestamp"] + command_line,
        # @libtorch's headers (symlinks to `root`) as inputs: their contents
        # are in the action key, so a new LibTorch rebuilds the PCH.
        inputs = depset(transitive = [deps.headers, cc_toolchain.all_files]),
        outputs = [pch],
        env = cc_common.get_environment_variables(
            feature_configuration = features,
            action_name = ACTION_NAMES.cpp_compile,
            variables = variables,
        ),
        mnemonic = "CppPch",
        progress_message = "Precompiling LibTorch (torch/torch.h)",
    )

    # The PCH travels as a header, so it is an input of every dependent's
    # compile action; the dependents' copts name it (defs.bzl).
    own = CcInfo(compilation_context = cc_common.create_compilation_context(headers = depset([pch])))
    return [
        DefaultInfo(files = depset([pch])),
        cc_common.merge_cc_infos(cc_infos = [own] + [d[CcInfo] for d in ctx.attr.deps]),
    ]

torch_pch = rule(
    implementation = _torch_pch_impl,
    attrs = {
        "include_root": attr.string(mandatory = True, doc = "where LibTorch's headers really are (ATen/, c10/, torch/)"),
        "deps": attr.label_list(providers = [CcInfo]),
        "copts": attr.string_list(doc = "the copts every carnet_cc_* target gets (CARNET_COPTS)"),
        "_cc_toolchain": attr.label(default = Label("@bazel_tools//tools/cpp:current_cc_toolchain")),
    },
    fragments = ["cpp"],
    toolchains = ["@bazel_tools//tools/cpp:toolchain_type"],
    incompatible_use_toolchain_transition = True,
)
