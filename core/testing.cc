#include "core/testing.h"

#include <cstdlib>

#include "mujoco/mujoco.h"

namespace carnet {
namespace {

void FailOnWarning(const char* message) { ADD_FAILURE() << "MuJoCo warning: " << message; }

}  // namespace

std::string TestTempDir(const std::string& name) {
  const char* base = std::getenv("TEST_TMPDIR");
  return std::string(base != nullptr ? base : "/tmp") + "/" + name;
}

MujocoWarningGuard::MujocoWarningGuard() : previous_(mju_user_warning) { mju_user_warning = FailOnWarning; }

MujocoWarningGuard::~MujocoWarningGuard() { mju_user_warning = previous_; }

void FailOnMujocoWarnings::SetUp() {
  previous_ = mju_user_warning;
  mju_user_warning = FailOnWarning;
}

void FailOnMujocoWarnings::TearDown() { mju_user_warning = previous_; }

}  // namespace carnet
