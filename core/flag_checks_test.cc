#include "core/flag_checks.h"

#include <cmath>

#include "gtest/gtest.h"

namespace carnet {
namespace {

std::string Message(const absl::Status& s) { return std::string(s.message()); }

TEST(FlagChecks, IntegersOutOfRangeNameFlagValueAndBound) {
  EXPECT_TRUE(FlagAtLeast("jobs", 1, 1).ok());
  EXPECT_EQ(Message(FlagAtLeast("jobs", 0, 1)), "--jobs=0: must be at least 1");
  EXPECT_EQ(Message(FlagAtLeast("seeds", -1, 1)), "--seeds=-1: must be at least 1");
  EXPECT_EQ(FlagAtLeast("seeds", -1, 1).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(FlagInRange("size", 64, 16, 4096).ok());
  EXPECT_EQ(Message(FlagInRange("size", 0, 16, 4096)), "--size=0: must be in [16, 4096]");
}

TEST(FlagChecks, DoublesMustBeFiniteAndInRange) {
  EXPECT_TRUE(FlagFiniteInRange("temperature", 1.0, 0.0, 10.0).ok());
  EXPECT_FALSE(FlagFiniteInRange("temperature", -0.5, 0.0, 10.0).ok());
  EXPECT_FALSE(FlagFiniteInRange("temperature", std::nan(""), 0.0, 10.0).ok());
  EXPECT_EQ(Message(FlagFiniteInRange("temperature", INFINITY, 0.0, 10.0)),
            "--temperature=inf: must be a finite number in [0, 10]");
}

TEST(FlagChecks, RequiredAndEnumerated) {
  EXPECT_EQ(Message(FlagNonEmpty("out", "")), "--out is required");
  EXPECT_TRUE(FlagNonEmpty("out", "/tmp/x").ok());
  EXPECT_TRUE(FlagOneOf("rnn", "gru", {"gru", "lstm"}).ok());
  EXPECT_EQ(Message(FlagOneOf("rnn", "GRU", {"gru", "lstm"})), "--rnn=\"GRU\": must be one of gru, lstm");
}

TEST(FlagChecks, FirstErrorAndExit) {
  EXPECT_TRUE(FirstFlagError({absl::OkStatus(), absl::OkStatus()}).ok());
  EXPECT_EQ(Message(FirstFlagError({absl::OkStatus(), FlagAtLeast("a", 0, 1), FlagAtLeast("b", 0, 1)})),
            "--a=0: must be at least 1");
  ExitOnFlagErrors("prog", {absl::OkStatus()});  // returns
  EXPECT_EXIT(ExitOnFlagErrors("prog", {FlagAtLeast("jobs", 0, 1), FlagNonEmpty("out", "")}),
              ::testing::ExitedWithCode(2), "prog: --jobs=0: must be at least 1\nprog: --out is required");
}

}  // namespace
}  // namespace carnet
