#include "core/process_memory.h"

#include <cstdlib>
#include <cstring>

#include "gtest/gtest.h"

namespace carnet {
namespace {

// 64 MiB touched page by page raise both figures by about that much; freed,
// the current one falls back while the peak stays. The kernel syncs its
// per-thread RSS counters lazily (up to 64 pages each), hence 1 MiB of slack
// between two reads.
TEST(ProcessMemory, PeakAndCurrentFollowATouchedBlock) {
  const double rss_before = RssMiB();
  ASSERT_GT(rss_before, 0);
  ASSERT_GE(PeakRssMiB(), rss_before - 1);
  constexpr size_t kBytes = 64u << 20;
  char* block = static_cast<char*>(std::malloc(kBytes));  // above the mmap threshold: returned on free
  ASSERT_NE(block, nullptr);
  std::memset(block, 1, kBytes);
  const double rss_with = RssMiB();
  EXPECT_GE(rss_with - rss_before, 60);
  EXPECT_GE(PeakRssMiB(), rss_with - 1);
  volatile char sink = block[kBytes - 1];
  (void)sink;
  std::free(block);
  EXPECT_LT(RssMiB(), rss_with - 60);
  EXPECT_GE(PeakRssMiB(), rss_with - 1);
}

}  // namespace
}  // namespace carnet
