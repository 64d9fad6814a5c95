#include "core/process_time.h"

#include <cmath>

#include "gtest/gtest.h"

namespace carnet {
namespace {

TEST(ProcessTime, CpuTimeGrowsWithWorkAndTheWallClockWithIt) {
  const double cpu0 = ProcessCpuSeconds(), wall0 = MonotonicSeconds();
  volatile double x = 0;
  for (int i = 0; i < 20000000; ++i) x = x + std::sqrt(static_cast<double>(i));
  const double cpu = ProcessCpuSeconds() - cpu0, wall = MonotonicSeconds() - wall0;
  EXPECT_GT(cpu, 0.0);
  EXPECT_GT(wall, 0.0);
  // One busy thread: its CPU time cannot exceed the wall time by more than
  // the clocks' resolution.
  EXPECT_LE(cpu, wall + 0.01);
  EXPECT_GE(LoadAverage1m(), 0.0);  // Linux has /proc/loadavg
}

}  // namespace
}  // namespace carnet
