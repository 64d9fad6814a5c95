#include "core/build_stamp.h"

#include "gtest/gtest.h"

namespace carnet {
namespace {

// Linked with //core:build_stamp_linked: the generated source registered the
// stable workspace status before main(): this checkout's commit, or "unknown"
// without a git checkout.
TEST(BuildStampTest, TheLinkedStampIsRegistered) {
  const BuildStamp& s = ThisBuild();
  EXPECT_TRUE(s.stamped);
  EXPECT_TRUE(s.git_commit == "unknown" || s.git_commit.size() == 40) << s.git_commit;
  EXPECT_TRUE(s.git_dirty == "true" || s.git_dirty == "false" || s.git_dirty == "unknown") << s.git_dirty;
}

TEST(BuildStampTest, DescribesEachState) {
  BuildStamp s;
  EXPECT_EQ(s.Describe(), "unstamped");
  EXPECT_FALSE(s.clean());
  s.stamped = true;
  EXPECT_EQ(s.Describe(), "unknown commit");
  s.git_commit = "abc";
  s.git_dirty = "true";
  EXPECT_EQ(s.Describe(), "abc (dirty)");
  EXPECT_FALSE(s.clean());
  s.git_dirty = "false";
  EXPECT_EQ(s.Describe(), "abc");
  EXPECT_TRUE(s.clean());
}

}  // namespace
}  // namespace carnet
