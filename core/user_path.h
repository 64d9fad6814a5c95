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

}  // namespace carnet

#endif  // CARNET_CORE_USER_PATH_H_
