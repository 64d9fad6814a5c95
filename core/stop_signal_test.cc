#include "core/stop_signal.h"

#include <signal.h>

#include "gtest/gtest.h"

namespace carnet {
namespace {

TEST(StopSignal, SigtermRaisesTheFlagInsteadOfEndingTheProcess) {
  const std::atomic<bool>* stop = StopOnSigterm();
  ASSERT_NE(stop, nullptr);
  EXPECT_FALSE(stop->load());
  ASSERT_EQ(::raise(SIGTERM), 0);  // still running afterwards
  EXPECT_TRUE(stop->load());
  EXPECT_EQ(StopOnSigterm(), stop);
  EXPECT_EQ(kStoppedExitStatus, 75);  // EX_TEMPFAIL, what the Slurm scripts requeue on
}

}  // namespace
}  // namespace carnet
