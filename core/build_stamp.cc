#include "core/build_stamp.h"

namespace carnet {
namespace {

// A function-local static: registration runs during static initialisation,
// possibly before this file's own globals would be constructed.
BuildStamp& Stamp() {
  static BuildStamp stamp;
  return stamp;
}

}  // namespace

std::string BuildStamp::Describe() const {
  if (!stamped) return "unstamped";
  if (git_commit == "unknown") return "unknown commit";
  if (git_dirty == "true") return git_commit + " (dirty)";
  if (git_dirty == "false") return git_commit;
  return git_commit + " (dirty flag unknown)";
}

const BuildStamp& ThisBuild() { return Stamp(); }

bool RegisterBuildStamp(const char* git_commit, const char* git_dirty) {
  BuildStamp& s = Stamp();
  s.stamped = true;
  s.git_commit = git_commit;
  s.git_dirty = git_dirty;
  return true;
}

}  // namespace carnet
