// The build a binary came from: the git commit and dirty flag that Bazel's
// workspace status (tools/workspace_status.sh, set in .bazelrc) stamps into
// the binaries linking //core:build_stamp_linked. The stamp is a generated
// source of its own, so a new commit relinks only those binaries (the ones
// that train: //train:run, //rl:train_dqn, //experiments:runner) and nothing
// that merely depends on //core:build_stamp.
#ifndef CARNET_CORE_BUILD_STAMP_H_
#define CARNET_CORE_BUILD_STAMP_H_

#include <string>

namespace carnet {

struct BuildStamp {
  bool stamped = false;                // false: the binary links no stamp (tests, tools)
  std::string git_commit = "unknown";  // "unknown": built outside a git checkout or without the status command
  std::string git_dirty = "unknown";   // "true" | "false" | "unknown": tracked files modified at build time
  // Clean and known: the binary is exactly the commit's source.
  bool clean() const { return stamped && git_commit != "unknown" && git_dirty == "false"; }
  // "<commit>", "<commit> (dirty)", "unknown commit", "unstamped".
  std::string Describe() const;
  bool operator==(const BuildStamp& o) const {
    return stamped == o.stamped && git_commit == o.git_commit && git_dirty == o.git_dirty;
  }
};

// This binary's stamp.
const BuildStamp& ThisBuild();

// Called once, during static initialisation, by the generated stamp source.
bool RegisterBuildStamp(const char* git_commit, const char* git_dirty);

}  // namespace carnet

#endif  // CARNET_CORE_BUILD_STAMP_H_
