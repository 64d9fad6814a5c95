#include "rl/sum_tree.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "core/seeding.h"
#include "gtest/gtest.h"

namespace carnet::rl {
namespace {

TEST(SumTree, TotalsMinAndUpdates) {
  SumTree tree(5);  // not a power of two: leaf_base 8, three unused leaves
  EXPECT_EQ(tree.Total(), 0.0);
  EXPECT_EQ(tree.Min(), std::numeric_limits<double>::infinity());
  const double p[5] = {0.5, 2.0, 1.25, 4.0, 0.25};
  for (int i = 0; i < 5; ++i) tree.Set(i, p[i]);
  EXPECT_EQ(tree.Total(), 8.0);  // exact in binary
  EXPECT_EQ(tree.Min(), 0.25);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(tree.Get(i), p[i]);

  tree.Set(4, 3.0);  // the minimum moves and the total follows the update
  EXPECT_EQ(tree.Total(), 10.75);
  EXPECT_EQ(tree.Min(), 0.5);
  tree.Set(0, 0.0);
  EXPECT_EQ(tree.Total(), 10.25);
  EXPECT_EQ(tree.Min(), 0.0);
}

TEST(SumTree, TotalMatchesSumAfterManyRandomUpdates) {
  SumTree tree(1000);
  std::vector<double> leaves(1000, 0.0);
  std::mt19937_64 rng(DeriveSeed(1, "sum_tree_updates"));
  std::uniform_real_distribution<double> value(0.0, 10.0);
  std::uniform_int_distribution<int64_t> index(0, 999);
  for (int k = 0; k < 20000; ++k) {
    const int64_t i = index(rng);
    leaves[i] = value(rng);
    tree.Set(i, leaves[i]);
  }
  double total = 0, min = std::numeric_limits<double>::infinity();
  for (double v : leaves) total += v, min = std::min(min, v);
  EXPECT_NEAR(tree.Total(), total, 1e-9 * total);
  EXPECT_EQ(tree.Min(), min);
}

TEST(SumTree, FindPrefixSumBoundaries) {
  SumTree tree(4);
  tree.Set(0, 1.0);
  tree.Set(1, 0.0);
  tree.Set(2, 2.0);
  tree.Set(3, 3.0);
  // cumulative: [0,1) -> 0, [1,3) -> 2, [3,6) -> 3; leaf 1 (priority 0) never.
  EXPECT_EQ(tree.FindPrefixSum(0.0), 0);
  EXPECT_EQ(tree.FindPrefixSum(0.999), 0);
  EXPECT_EQ(tree.FindPrefixSum(1.0), 2);
  EXPECT_EQ(tree.FindPrefixSum(2.999), 2);
  EXPECT_EQ(tree.FindPrefixSum(3.0), 3);
  EXPECT_EQ(tree.FindPrefixSum(5.999), 3);
  // A mass at or past the total (rounding) stays on a non-empty leaf.
  EXPECT_EQ(tree.FindPrefixSum(6.0), 3);
  SumTree sparse(6);
  sparse.Set(1, 1.0);
  EXPECT_EQ(sparse.FindPrefixSum(1.0), 1);  // leaves 2..7 are empty
}

// One million independent draws land on each leaf in proportion to its
// priority: Pearson's chi-square with 9 degrees of freedom stays below
// 27.88 (p = 0.001), and no frequency is off by more than 1% relative.
TEST(SumTree, SamplingFrequenciesMatchPriorities) {
  constexpr int kLeaves = 10;
  constexpr int kDraws = 1000000;
  SumTree tree(kLeaves);
  double total = 0;
  for (int i = 0; i < kLeaves; ++i) {
    tree.Set(i, i + 1.0);
    total += i + 1.0;
  }
  std::mt19937_64 rng(DeriveSeed(7, "sum_tree_sampling"));
  std::uniform_real_distribution<double> uniform(0.0, tree.Total());
  std::vector<int64_t> counts(kLeaves, 0);
  for (int k = 0; k < kDraws; ++k) ++counts[tree.FindPrefixSum(uniform(rng))];
  double chi2 = 0, max_rel = 0;
  for (int i = 0; i < kLeaves; ++i) {
    const double expected = kDraws * (i + 1.0) / total;
    chi2 += (counts[i] - expected) * (counts[i] - expected) / expected;
    max_rel = std::max(max_rel, std::abs(counts[i] - expected) / expected);
  }
  std::printf("chi-square %.3f (9 dof), max relative deviation %.5f\n", chi2, max_rel);
  EXPECT_LT(chi2, 27.88);
  EXPECT_LT(max_rel, 0.01);
}

}  // namespace
}  // namespace carnet::rl
