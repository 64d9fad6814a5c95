#include "core/user_path.h"

#include <unistd.h>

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

std::string FromRunfiles(const std::string& path) {
  const auto exists = [](const std::string& p) { return access(p.c_str(), F_OK) == 0; };
  if (path.empty() || path[0] == '/' || exists(path)) return path;
  constexpr char kWorkspace[] = "/carnet_bench/";
  if (const char* dir = std::getenv("RUNFILES_DIR"); dir != nullptr && *dir != '\0') {
    const std::string candidate = std::string(dir) + kWorkspace + path;
    if (exists(candidate)) return candidate;
  }
  char exe[4096];
  const ssize_t n = readlink("/proc/self/exe", exe, sizeof(exe) - 1);
  if (n > 0) {
    const std::string candidate = std::string(exe, n) + ".runfiles" + kWorkspace + path;
    if (exists(candidate)) return candidate;
  }
  return path;
}

}  // namespace carnet
