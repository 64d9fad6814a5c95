// Compiled with //bazel:base_pch (carnet_cc_test gives it to targets that
// depend on @absl or @nlohmann_json and not on LibTorch): this file
// includes neither, so it builds only while the PCH reaches the compile.
#include <gtest/gtest.h>

#ifndef __clang__
#error "the precompiled headers need clang (.bazelrc: --repo_env=CC=clang)"
#endif

namespace {

TEST(BasePchTest, AbseilAndJsonAreThereWithoutAnInclude) {
  const absl::StatusOr<int> parsed = nlohmann::json::parse(R"({"n": 3})").at("n").get<int>();
  ASSERT_TRUE(parsed.ok());
  EXPECT_EQ(absl::StrCat("n=", *parsed), "n=3");
  EXPECT_TRUE(absl::StrContains(absl::StrJoin(absl::StrSplit("a,b", ','), "+"), "a+b"));
}

}  // namespace
