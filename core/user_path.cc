#include "core/user_path.h"

#include <cstdlib>

namespace carnet {
namespace {

std::string Under(const char* variable, const std::string& path) {
  const char* base = std::getenv(variable);
  if (base == nullptr || path.empty() || path[0] == '/') return path;
  return std::string(base) + "/" + path;
}

}  // namespace

std::string FromCallerDirectory(const std::string& path) { return Under("BUILD_WORKING_DIRECTORY", path); }

std::string FromWorkspace(const std::string& path) { return Under("BUILD_WORKSPACE_DIRECTORY", path); }

}  // namespace carnet
