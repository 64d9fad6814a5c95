#include "core/testing.h"

#include <filesystem>
#include <fstream>

#include "gtest/gtest-spi.h"
#include "gtest/gtest.h"
#include "mujoco/mujoco.h"

namespace carnet {
namespace {

TEST(TestingTest, TempDirIsUnderTheTestsTmpdir) {
  const char* base = std::getenv("TEST_TMPDIR");
  ASSERT_NE(base, nullptr);  // bazel test sets it
  EXPECT_EQ(TestTempDir("x"), std::string(base) + "/x");
}

TEST(TestingTest, FreshTestDirIsEmptyEachTime) {
  const std::string dir = FreshTestDir("fresh");
  ASSERT_TRUE(std::filesystem::is_directory(dir));
  std::ofstream(dir + "/left_over") << "x";
  EXPECT_EQ(FreshTestDir("fresh"), dir);
  EXPECT_TRUE(std::filesystem::is_empty(dir));
}

TEST(TestingTest, MujocoWarningsFailTheTestWhileTheGuardLives) {
  EXPECT_NONFATAL_FAILURE(
      {
        MujocoWarningGuard guard;
        mju_warning("contact buffer full");
      },
      "contact buffer full");
  void (*before)(const char*) = mju_user_warning;
  { MujocoWarningGuard guard; }
  EXPECT_EQ(mju_user_warning, before);  // restored
}

}  // namespace
}  // namespace carnet
