"""Precompiled headers built with the exact flags of the C++ compile actions.

A translation unit that includes LibTorch spends most of its 20-30 s in the
front end, parsing and instantiating torch's templates. Clang can precompile a header with
its template instantiations (-fpch-instantiate-templates), which gcc's .gch
cannot: such a TU then compiles in 5-8 s. After LibTorch, abseil's status
and string headers and nlohmann/json are what most of the project's TUs
parse again each time (1-1.7 s of a 5-7 s TU), so both PCHs hold those too
(`also`): //bazel:torch_pch for the targets that depend on @libtorch,
//bazel:base_pch for those that depend on @absl or @nlohmann_json only
(carnet_cc_* in defs.bzl picks one).

A PCH is only accepted by a compile with the same compiler, language and
code-generation options, so this rule asks the C++ toolchain for the command
line of an ordinary C++ compile (features of the compilation mode, --copt,
--cxxopt, the project's CARNET_COPTS, PIC as --force_pic makes every object)
rather than repeating flags: a new --copt or config (e.g. --config=asan)
rebuilds the PCHs with it.

A PCH records the absolute path of every header it read, and a compile that
uses it must see those files at those paths (clang checks their sizes, and
matches include guards and `#pragma once` by file identity). Paths inside a
Bazel sandbox differ from action to action, so the headers are compiled from
their real location in a system include dir (e.g. /usr/include; for
LibTorch TORCH_PCH_INCLUDE_ROOT of @libtorch): the dependents include the
same files from there (or through @libtorch's symlinks, which clang
recognises as the same files).

A PCH makes its headers' declarations visible to a TU that does not include
them: a missing #include shows only in a build without PCHs (an official
LibTorch, or gcc). ci/check_strict_deps still checks the deps.
"""

load("@bazel_tools//tools/build_defs/cc:action_names.bzl", "ACTION_NAMES")
load("@bazel_tools//tools/cpp:toolchain_utils.bzl", "find_cpp_toolchain")

def _precompiled_header_impl(ctx):
    cc_toolchain = find_cpp_toolchain(ctx)
    if cc_toolchain.compiler != "clang":
        fail("%s: the C++ toolchain's compiler is %r; the precompiled headers need clang (.bazelrc sets --repo_env=CC=clang)" % (ctx.label, cc_toolchain.compiler))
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
        source_file = ctx.attr.header,
        output_file = pch.path,
        user_compile_flags = ctx.fragments.cpp.copts + ctx.fragments.cpp.cxxopts + ctx.attr.copts,
        # Searched last, after the dependents' own -isystem dirs (e.g.
        # LibTorch's <ATen/...>, <c10/...> from its real root).
        system_include_directories = depset(ctx.attr.system_includes),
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
        # `also` first, as if the header began with their #includes.
        arguments = ["-x", "c++-header", "-fpch-instantiate-templates", "-Xclang", "-fno-pch-timestamp"] +
                    [a for h in ctx.attr.also for a in ["-include", h]] + command_line,
        # The deps' headers (e.g. @libtorch's symlinks to its real root) as
        # inputs: their contents are in the action key, so a new LibTorch
        # rebuilds the PCH. Headers in the toolchain's own system dirs (abseil,
        # nlohmann/json here) are not tracked, as in every C++ compile.
        inputs = depset(transitive = [deps.headers, cc_toolchain.all_files]),
        outputs = [pch],
        env = cc_common.get_environment_variables(
            feature_configuration = features,
            action_name = ACTION_NAMES.cpp_compile,
            variables = variables,
        ),
        mnemonic = "CppPch",
        progress_message = "Precompiling %s (%s)" % (ctx.label, ctx.attr.header.split("/")[-1]),
    )

    # The PCH travels as a header, so it is an input of every dependent's
    # compile action; the dependents' copts name it (defs.bzl).
    own = CcInfo(compilation_context = cc_common.create_compilation_context(headers = depset([pch])))
    return [
        DefaultInfo(files = depset([pch])),
        cc_common.merge_cc_infos(cc_infos = [own] + [d[CcInfo] for d in ctx.attr.deps]),
    ]

precompiled_header = rule(
    implementation = _precompiled_header_impl,
    attrs = {
        "header": attr.string(mandatory = True, doc = "absolute path of the header to precompile, as the dependents find it"),
        "also": attr.string_list(doc = "absolute paths of headers precompiled before it, as if it #included them first"),
        "system_includes": attr.string_list(doc = "include dirs the header's own #includes need (absolute)"),
        "deps": attr.label_list(providers = [CcInfo], doc = "the libraries whose headers these are"),
        "copts": attr.string_list(doc = "the copts every carnet_cc_* target gets (CARNET_COPTS)"),
        "_cc_toolchain": attr.label(default = Label("@bazel_tools//tools/cpp:current_cc_toolchain")),
    },
    fragments = ["cpp"],
    toolchains = ["@bazel_tools//tools/cpp:toolchain_type"],
    incompatible_use_toolchain_transition = True,
)
