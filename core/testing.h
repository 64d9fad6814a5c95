// Helpers for the project's tests (testonly), one place instead of a copy
// per test file:
//   TestTempDir    a path under the test's TEST_TMPDIR
//   FreshTestDir   the same path as an empty directory (removed, then made)
//   MujocoWarningGuard  turns every MuJoCo warning into a test failure while
//                  it lives, as MuJoCo's own test fixture does (a warning
//                  means the simulation left its valid range: contact
//                  buffer full, bad inertia, NaN state, ...).
// Each package's own fixtures live in <package>/testing.h the same way.
#ifndef CARNET_CORE_TESTING_H_
#define CARNET_CORE_TESTING_H_

#include <string>

#include "gtest/gtest.h"

namespace carnet {

// $TEST_TMPDIR/<name> (/tmp/<name> outside bazel test); not created.
std::string TestTempDir(const std::string& name);

// TestTempDir(name), emptied: whatever an earlier test left there is
// removed and the directory made again (a failure to do so fails the test).
std::string FreshTestDir(const std::string& name);

class MujocoWarningGuard {
 public:
  MujocoWarningGuard();
  ~MujocoWarningGuard();  // restores the previous handler
  MujocoWarningGuard(const MujocoWarningGuard&) = delete;
  MujocoWarningGuard& operator=(const MujocoWarningGuard&) = delete;

 private:
  void (*previous_)(const char*);
};

// The guard for a whole test binary, registered once at file scope:
//   const auto* const kNoMujocoWarnings =
//       ::testing::AddGlobalTestEnvironment(new carnet::FailOnMujocoWarnings);
class FailOnMujocoWarnings : public ::testing::Environment {
 public:
  void SetUp() override;
  void TearDown() override;

 private:
  void (*previous_)(const char*) = nullptr;
};

}  // namespace carnet

#endif  // CARNET_CORE_TESTING_H_
