#include "core/user_path.h"

#include <cstdlib>

#include "gtest/gtest.h"

namespace carnet {
namespace {

TEST(UserPath, RelativePathsTakeTheirBaseAndOthersStayAsTheyAre) {
  ::setenv("BUILD_WORKING_DIRECTORY", "/home/me/work", 1);
  ::setenv("BUILD_WORKSPACE_DIRECTORY", "/src/carnet", 1);
  EXPECT_EQ(FromCallerDirectory("out/run"), "/home/me/work/out/run");
  EXPECT_EQ(FromWorkspace("reports/runs"), "/src/carnet/reports/runs");
  EXPECT_EQ(FromCallerDirectory("/tmp/x"), "/tmp/x");
  EXPECT_EQ(FromWorkspace("/tmp/x"), "/tmp/x");
  EXPECT_EQ(FromCallerDirectory(""), "");
  EXPECT_EQ(FromWorkspace(""), "");
  ::unsetenv("BUILD_WORKING_DIRECTORY");
  ::unsetenv("BUILD_WORKSPACE_DIRECTORY");
  EXPECT_EQ(FromCallerDirectory("out/run"), "out/run");
  EXPECT_EQ(FromWorkspace("reports/runs"), "reports/runs");
}

}  // namespace
}  // namespace carnet
