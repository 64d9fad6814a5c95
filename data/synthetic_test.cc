#include "data/synthetic.h"

#include <cstdlib>
#include <set>

#include "absl/strings/str_cat.h"
#include "core/atomic_file.h"
#include "core/testing.h"
#include "data/action_classes.h"
#include "data/dataset.h"
#include "gtest/gtest.h"

namespace carnet::data {
namespace {

TEST(SyntheticTest, SameSeedSameBytesAndEveryClassAppears) {
  SyntheticOptions o;
  o.num_logs = 2;
  o.steps_per_log = 60;
  o.width = o.height = 4;
  ASSERT_TRUE(WriteSyntheticDataset(TestTempDir("syn_a"), o).ok());
  ASSERT_TRUE(WriteSyntheticDataset(TestTempDir("syn_b"), o).ok());
  o.seed = 2;
  ASSERT_TRUE(WriteSyntheticDataset(TestTempDir("syn_c"), o).ok());
  const std::string a = *ReadFile(TestTempDir("syn_a") + "/shard_000001.bin");
  EXPECT_EQ(a, *ReadFile(TestTempDir("syn_b") + "/shard_000001.bin"));
  EXPECT_NE(a, *ReadFile(TestTempDir("syn_c") + "/shard_000001.bin"));  // other controls

  auto ds = Dataset::Open(TestTempDir("syn_a"));
  ASSERT_TRUE(ds.ok());
  std::set<int> classes;
  for (int log = 0; log < 2; ++log) {
    for (int t = 0; t < 60; ++t) {
      float s[4];
      ASSERT_TRUE((*ds)->ReadSensors(log, t, s).ok());
      classes.insert(ActionClass(s[0], s[1], s[2]));
      EXPECT_GE(s[3], 0.0f);  // speed never negative
    }
  }
  EXPECT_EQ(classes.size(), 9u);
}

}  // namespace
}  // namespace carnet::data
