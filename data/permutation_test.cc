#include "data/permutation.h"

#include <algorithm>

#include "gtest/gtest.h"

namespace carnet::data {
namespace {

TEST(PermutationTest, IsAPermutationAndReproducible) {
  const std::vector<int64_t> a = SeededPermutation(1000, 7), b = SeededPermutation(1000, 7);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, SeededPermutation(1000, 8));
  std::vector<int64_t> sorted = a;
  std::sort(sorted.begin(), sorted.end());
  for (int64_t i = 0; i < 1000; ++i) EXPECT_EQ(sorted[i], i);
}

// Pinned values: a change of algorithm would silently change every
// experiment's data order, so it must show up here.
TEST(PermutationTest, PinnedOrder) {
  EXPECT_EQ(SeededPermutation(8, 42), (std::vector<int64_t>{2, 1, 5, 3, 0, 7, 4, 6}));
}

// Every element lands in every position about equally often.
TEST(PermutationTest, PositionsAreUniform) {
  const int n = 5, trials = 50000;
  std::vector<std::vector<int>> count(n, std::vector<int>(n, 0));
  for (int t = 0; t < trials; ++t) {
    const auto p = SeededPermutation(n, 1000 + t);
    for (int i = 0; i < n; ++i) ++count[i][p[i]];
  }
  // Expected 10000 each; binomial sd ~ 89: allow 5 sd.
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) EXPECT_NEAR(count[i][j], trials / n, 450) << i << "," << j;
}

}  // namespace
}  // namespace carnet::data
