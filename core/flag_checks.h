// Range checks for command-line flags. A flag out of range is an error, not
// a silent fallback to a default: each check names the flag, the value and
// what is allowed, and a binary exits non-zero (ExitOnFlagErrors) before it
// touches anything.
#ifndef CARNET_CORE_FLAG_CHECKS_H_
#define CARNET_CORE_FLAG_CHECKS_H_

#include <cstdint>
#include <initializer_list>
#include <string>

#include "absl/status/status.h"

namespace carnet {

// "--jobs=0: must be at least 1".
absl::Status FlagAtLeast(const std::string& flag, int64_t value, int64_t min);
// min <= value <= max.
absl::Status FlagInRange(const std::string& flag, int64_t value, int64_t min, int64_t max);
// A finite double within [min, max].
absl::Status FlagFiniteInRange(const std::string& flag, double value, double min, double max);
// A required path or name.
absl::Status FlagNonEmpty(const std::string& flag, const std::string& value);
// One of `allowed` (compared exactly).
absl::Status FlagOneOf(const std::string& flag, const std::string& value, std::initializer_list<const char*> allowed);

// The first error of `checks`, or OK.
absl::Status FirstFlagError(std::initializer_list<absl::Status> checks);

// Prints "<program>: <message>" for every failed check and exits with
// status 2 (a usage error) if any failed.
void ExitOnFlagErrors(const char* program, std::initializer_list<absl::Status> checks);

}  // namespace carnet

#endif  // CARNET_CORE_FLAG_CHECKS_H_
