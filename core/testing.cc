#include "core/testing.h"

#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "mujoco/mujoco.h"

namespace carnet {
namespace {

void FailOnWarning(const char* message) { ADD_FAILURE() << "MuJoCo warning: " << message; }

}  // namespace

std::string TestTempDir(const std::string& name) {
  const char* base = std::getenv("TEST_TMPDIR");
  return std::string(base != nullptr ? base : "/tmp") + "/" + name;
}

std::string FreshTestDir(const std::string& name) {
  const std::string dir = TestTempDir(name);
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  EXPECT_FALSE(ec) << "cannot remove " << dir << ": " << ec.message();
  std::filesystem::create_directories(dir, ec);
  EXPECT_FALSE(ec) << "cannot make " << dir << ": " << ec.message();
  return dir;
}

MujocoWarningGuard::MujocoWarningGuard() : previous_(mju_user_warning) { mju_user_warning = FailOnWarning; }

MujocoWarningGuard::~MujocoWarningGuard() { mju_user_warning = previous_; }

void FailOnMujocoWarnings::SetUp() {
  previous_ = mju_user_warning;
  mju_user_warning = FailOnWarning;
}

void FailOnMujocoWarnings::TearDown() { mju_user_warning = previous_; }

}  // namespace carnet
