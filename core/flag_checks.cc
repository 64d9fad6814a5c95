#include "core/flag_checks.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace carnet {

absl::Status FlagAtLeast(const std::string& flag, int64_t value, int64_t min) {
  if (value >= min) return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrCat("--", flag, "=", value, ": must be at least ", min));
}

absl::Status FlagInRange(const std::string& flag, int64_t value, int64_t min, int64_t max) {
  if (value >= min && value <= max) return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrCat("--", flag, "=", value, ": must be in [", min, ", ", max, "]"));
}

absl::Status FlagFiniteInRange(const std::string& flag, double value, double min, double max) {
  if (std::isfinite(value) && value >= min && value <= max) return absl::OkStatus();
  return absl::InvalidArgumentError(
      absl::StrCat("--", flag, "=", value, ": must be a finite number in [", min, ", ", max, "]"));
}

absl::Status FlagNonEmpty(const std::string& flag, const std::string& value) {
  if (!value.empty()) return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrCat("--", flag, " is required"));
}

absl::Status FlagOneOf(const std::string& flag, const std::string& value, std::initializer_list<const char*> allowed) {
  for (const char* a : allowed) {
    if (value == a) return absl::OkStatus();
  }
  return absl::InvalidArgumentError(
      absl::StrCat("--", flag, "=\"", value, "\": must be one of ", absl::StrJoin(allowed, ", ")));
}

absl::Status FirstFlagError(std::initializer_list<absl::Status> checks) {
  for (const absl::Status& s : checks) {
    if (!s.ok()) return s;
  }
  return absl::OkStatus();
}

void ExitOnFlagErrors(const char* program, std::initializer_list<absl::Status> checks) {
  bool failed = false;
  for (const absl::Status& s : checks) {
    if (s.ok()) continue;
    std::fprintf(stderr, "%s: %s\n", program, std::string(s.message()).c_str());
    failed = true;
  }
  if (failed) std::exit(2);
}

}  // namespace carnet
