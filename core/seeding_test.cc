#include "core/seeding.h"

#include <set>

#include "gtest/gtest.h"

namespace carnet {
namespace {

TEST(Seeding, DerivationIsFixedAcrossBuilds) {
  // Pinned values: changing the derivation silently changes every experiment.
  EXPECT_EQ(MixSeed(0), 0xe220a8397b1dcdafULL);
  EXPECT_EQ(DeriveSeed(42, "data"), DeriveSeed(42, "data"));
  EXPECT_NE(DeriveSeed(42, "data"), DeriveSeed(42, "init"));
  EXPECT_NE(DeriveSeed(42, "data"), DeriveSeed(43, "data"));
}

TEST(Seeding, StreamsAreDistinctAndRecorded) {
  SeedTree tree(7);
  std::set<uint64_t> seen;
  for (int i = 0; i < 1000; ++i) seen.insert(tree.Seed("repeat" + std::to_string(i)));
  EXPECT_EQ(seen.size(), 1000u);
  EXPECT_EQ(tree.derived().size(), 1000u);
  EXPECT_EQ(tree.derived().at("repeat5"), DeriveSeed(7, "repeat5"));
}

TEST(Seeding, SameSeedSameStream) {
  SeedTree a(123), b(123);
  auto ra = a.Rng("shuffle");
  auto rb = b.Rng("shuffle");
  for (int i = 0; i < 100; ++i) ASSERT_EQ(ra(), rb());
  EXPECT_EQ(a.Child("stage").Seed("x"), DeriveSeed(DeriveSeed(123, "stage"), "x"));
}

}  // namespace
}  // namespace carnet
