#include "core/user_path.h"

#include <unistd.h>

#include <cstdlib>
#include <string>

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

// Started outside its runfiles (a working directory without the file), a
// binary finds its data under $RUNFILES_DIR/carnet_bench.
TEST(UserPath, DataFilesAreFoundInTheRunfilesTreeFromAnyWorkingDirectory) {
  const std::string root = std::string(std::getenv("TEST_TMPDIR")) + "/runfiles_case";
  ASSERT_EQ(std::system(("mkdir -p " + root + "/runfiles/carnet_bench/envs/towns " + root + "/elsewhere").c_str()), 0);
  ASSERT_EQ(std::system(("touch " + root + "/runfiles/carnet_bench/envs/towns/t.json").c_str()), 0);
  char cwd[4096];
  ASSERT_NE(getcwd(cwd, sizeof(cwd)), nullptr);
  const char* saved = std::getenv("RUNFILES_DIR");
  const std::string saved_runfiles = saved == nullptr ? "" : saved;
  ASSERT_EQ(chdir((root + "/elsewhere").c_str()), 0);
  ::setenv("RUNFILES_DIR", (root + "/runfiles").c_str(), 1);
  EXPECT_EQ(FromRunfiles("envs/towns/t.json"), root + "/runfiles/carnet_bench/envs/towns/t.json");
  // Found from the working directory: as given.
  ASSERT_EQ(chdir((root + "/runfiles/carnet_bench").c_str()), 0);
  EXPECT_EQ(FromRunfiles("envs/towns/t.json"), "envs/towns/t.json");
  // Absolute, empty and missing paths stay as they are.
  EXPECT_EQ(FromRunfiles("/etc/hostname"), "/etc/hostname");
  EXPECT_EQ(FromRunfiles(""), "");
  EXPECT_EQ(FromRunfiles("envs/towns/missing.json"), "envs/towns/missing.json");
  ASSERT_EQ(chdir(cwd), 0);
  if (saved == nullptr) {
    ::unsetenv("RUNFILES_DIR");
  } else {
    ::setenv("RUNFILES_DIR", saved_runfiles.c_str(), 1);
  }
}

}  // namespace
}  // namespace carnet
