// `bazel run` starts a binary inside its runfiles tree, so a relative path
// typed on the command line needs a base. Absolute and empty paths, and any
// path outside `bazel run` (the variable unset), come back unchanged.
#ifndef CARNET_CORE_USER_PATH_H_
#define CARNET_CORE_USER_PATH_H_

#include <string>

namespace carnet {

// Relative to the directory `bazel run` was typed in (BUILD_WORKING_DIRECTORY).
std::string FromCallerDirectory(const std::string& path);

// Relative to the workspace root (BUILD_WORKSPACE_DIRECTORY).
std::string FromWorkspace(const std::string& path);

// A data file of the build, named relative to the workspace (e.g.
// envs/towns/town01.json): as given when it exists from the working
// directory (`bazel run`, `bazel test`, or a binary started in the workspace
// root); otherwise inside the binary's runfiles tree, so that bazel-bin/...
// started from anywhere finds its data: $RUNFILES_DIR/carnet_bench/<path>,
// then <the binary>.runfiles/carnet_bench/<path>. Absolute and empty paths,
// and a path found nowhere, come back unchanged (the reader's error names it).
std::string FromRunfiles(const std::string& path);

}  // namespace carnet

#endif  // CARNET_CORE_USER_PATH_H_
