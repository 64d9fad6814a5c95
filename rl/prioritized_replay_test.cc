#include "rl/prioritized_replay.h"

#include <torch/torch.h>

#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/seeding.h"
#include "gtest/gtest.h"

namespace carnet::rl {
namespace {

std::unique_ptr<PrioritizedReplay> MakeReplay(ReplayConfig config, std::vector<int64_t> shape, uint64_t seed = 1) {
  auto replay = PrioritizedReplay::Create(config, std::move(shape), seed);
  EXPECT_TRUE(replay.ok()) << replay.status();
  return std::move(replay).value();
}

// A transition whose observation is filled with `value`.
Transition Filled(const std::vector<int64_t>& shape, float value, int64_t action = 0) {
  Transition t;
  t.obs = torch::full(shape, value);
  t.next_obs = torch::full(shape, value + 1);
  t.action = action;
  t.reward = value;
  t.discount = 0.99f;
  return t;
}

TEST(PrioritizedReplay, RejectsBadConfigAndInputs) {
  ReplayConfig config;
  config.capacity = 0;
  EXPECT_FALSE(PrioritizedReplay::Create(config, {2}, 1).ok());
  config = ReplayConfig();
  config.beta_start = 1.5;
  EXPECT_FALSE(PrioritizedReplay::Create(config, {2}, 1).ok());
  config = ReplayConfig();
  config.storage = ObsStorage::kUint8;
  auto replay = MakeReplay(config, {2});
  EXPECT_EQ(replay->Add(Filled({2}, 1.f)).code(), absl::StatusCode::kInvalidArgument);  // float into uint8
  EXPECT_EQ(replay->Add(Filled({3}, 1.f)).code(), absl::StatusCode::kInvalidArgument);  // wrong shape
  EXPECT_EQ(replay->Sample(4, 0.4).status().code(), absl::StatusCode::kFailedPrecondition);  // empty
  EXPECT_FALSE(ParseObsStorage("float64").ok());
}

TEST(PrioritizedReplay, StoresCompactObservationsExactly) {
  ReplayConfig config;
  config.capacity = 3;
  config.storage = ObsStorage::kUint8;
  auto frames = MakeReplay(config, {2, 2});
  Transition t;
  t.obs = torch::tensor({0, 17, 200, 255}, torch::kByte).reshape({2, 2});
  t.next_obs = torch::tensor({1, 2, 3, 254}, torch::kByte).reshape({2, 2});
  t.action = 4;
  ASSERT_TRUE(frames->Add(t).ok());
  auto batch = frames->Sample(2, 0.4);
  ASSERT_TRUE(batch.ok());
  EXPECT_TRUE(torch::equal(batch->obs[0], t.obs.to(torch::kFloat)));
  EXPECT_TRUE(torch::equal(batch->next_obs[1], t.next_obs.to(torch::kFloat)));
  EXPECT_EQ(batch->actions[0].item<int64_t>(), 4);

  config.storage = ObsStorage::kFloat16;
  auto half = MakeReplay(config, {4});
  config.storage = ObsStorage::kFloat32;
  auto full = MakeReplay(config, {4});
  Transition f = Filled({4}, 0.1f);
  ASSERT_TRUE(half->Add(f).ok());
  auto hb = half->Sample(1, 0.4);
  ASSERT_TRUE(hb.ok());
  EXPECT_TRUE(torch::equal(hb->obs[0], f.obs.to(torch::kHalf).to(torch::kFloat)));  // rounded once, to fp16
  EXPECT_NE(hb->obs[0][0].item<float>(), 0.1f);
  // float16 observations take half the bytes of float32 ones.
  const int64_t scalars = full->MemoryBytes() - 2 * 3 * 4 * 4;
  EXPECT_EQ(half->MemoryBytes(), scalars + 2 * 3 * 4 * 2);
}

TEST(PrioritizedReplay, RingOverwritesOldestAtMaxPriority) {
  ReplayConfig config;
  config.capacity = 3;
  auto replay = MakeReplay(config, {1});
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(replay->Add(Filled({1}, i)).ok());
  EXPECT_EQ(replay->size(), 3);
  ASSERT_TRUE(replay->UpdatePriorities({1}, {3.0}).ok());
  // The 4th transition overwrites slot 0 and enters at the maximum priority so far.
  ASSERT_TRUE(replay->Add(Filled({1}, 3.f)).ok());
  EXPECT_EQ(replay->size(), 3);
  const double max_p = std::pow(3.0 + 1e-6, 0.6);
  EXPECT_DOUBLE_EQ(replay->Probability(0), max_p / (2 * max_p + 1.0));
  auto batch = replay->Sample(64, 0.4);
  ASSERT_TRUE(batch.ok());
  for (int64_t k = 0; k < 64; ++k) {
    if (batch->indices[k] == 0) {
      EXPECT_EQ(batch->rewards[k].item<float>(), 3.f);
    }
  }
}

// Weights against values computed by hand (Python, double precision):
// priorities (|td| + 1e-6)^0.6 for td = 0.5, 1, 2, 3, P = p / sum(p),
// w = (N P)^-beta / max_j (N P_j)^-beta.
TEST(PrioritizedReplay, ImportanceWeightsMatchHandComputedValues) {
  ReplayConfig config;
  config.capacity = 4;
  auto replay = MakeReplay(config, {1});
  for (int i = 0; i < 4; ++i) ASSERT_TRUE(replay->Add(Filled({1}, i)).ok());
  ASSERT_TRUE(replay->UpdatePriorities({0, 1, 2, 3}, {-0.5, 1.0, 2.0, -3.0}).ok());
  const double probability[4] = {0.12914451512868486, 0.19574636360682313, 0.29669591714430815, 0.37841320412018375};
  const double weight_beta_04[4] = {1.0, 0.8467455155811218, 0.7169778821195822, 0.6504948665438081};
  const double weight_beta_1[4] = {1.0, 0.6597543512383454, 0.4352756733955022, 0.3412790931250609};
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(replay->Probability(i), probability[i], 1e-15);
  for (double beta : {0.4, 1.0}) {
    auto batch = replay->Sample(64, beta);
    ASSERT_TRUE(batch.ok());
    std::vector<int> seen(4, 0);
    for (int64_t k = 0; k < 64; ++k) {
      const int64_t slot = batch->indices[k];
      ++seen[slot];
      EXPECT_NEAR(batch->weights[k].item<float>(), beta == 1.0 ? weight_beta_1[slot] : weight_beta_04[slot], 1e-6);
      EXPECT_EQ(batch->rewards[k].item<float>(), static_cast<float>(slot));  // columns follow the slot
    }
    for (int i = 0; i < 4; ++i) EXPECT_GT(seen[i], 0);
  }
}

TEST(PrioritizedReplay, BetaAnnealsLinearlyToOne) {
  ReplayConfig config;
  config.beta_anneal_steps = 1000;
  auto replay = MakeReplay(config, {1});
  EXPECT_DOUBLE_EQ(replay->BetaAt(0), 0.4);
  EXPECT_DOUBLE_EQ(replay->BetaAt(500), 0.7);
  EXPECT_DOUBLE_EQ(replay->BetaAt(1000), 1.0);
  EXPECT_DOUBLE_EQ(replay->BetaAt(5000), 1.0);
}

// 1,000,000 slots (15,625 stratified batches of 64) over 10 transitions of
// priorities 1..10 (alpha 1): every frequency within 1% of its exact
// proportion, and chi-square (9 dof) below 27.88 (p = 0.001 for independent
// draws; stratification only lowers the variance).
TEST(PrioritizedReplay, SamplingFrequenciesMatchPriorities) {
  ReplayConfig config;
  config.capacity = 10;
  config.alpha = 1.0;
  config.priority_epsilon = 1e-12;
  auto replay = MakeReplay(config, {1}, DeriveSeed(3, "replay_frequencies"));
  std::vector<int64_t> slots;
  std::vector<double> td;
  for (int i = 0; i < 10; ++i) {
    ASSERT_TRUE(replay->Add(Filled({1}, i)).ok());
    slots.push_back(i);
    td.push_back(i + 1.0 - 1e-12);
  }
  ASSERT_TRUE(replay->UpdatePriorities(slots, td).ok());
  std::vector<int64_t> counts(10, 0);
  constexpr int kBatches = 15625, kBatch = 64;
  for (int b = 0; b < kBatches; ++b) {
    auto batch = replay->Sample(kBatch, 0.4);
    ASSERT_TRUE(batch.ok());
    for (int64_t slot : batch->indices) ++counts[slot];
  }
  double chi2 = 0, max_rel = 0;
  for (int i = 0; i < 10; ++i) {
    const double expected = kBatches * kBatch * (i + 1.0) / 55.0;
    chi2 += (counts[i] - expected) * (counts[i] - expected) / expected;
    max_rel = std::max(max_rel, std::abs(counts[i] - expected) / expected);
  }
  std::printf("chi-square %.3f (9 dof), max relative deviation %.5f\n", chi2, max_rel);
  EXPECT_LT(chi2, 27.88);
  EXPECT_LT(max_rel, 0.01);
}

TEST(PrioritizedReplay, SaveAndLoadContinueTheSameSamples) {
  ReplayConfig config;
  config.capacity = 8;
  config.storage = ObsStorage::kFloat16;
  auto replay = MakeReplay(config, {3}, 11);
  for (int i = 0; i < 11; ++i) ASSERT_TRUE(replay->Add(Filled({3}, 0.25f * i, i % 9)).ok());
  ASSERT_TRUE(replay->UpdatePriorities({2, 5, 7}, {0.3, 4.0, 1.5}).ok());
  ASSERT_TRUE(replay->Sample(16, 0.5).ok());  // advance the RNG before saving

  torch::serialize::OutputArchive out;
  replay->SaveTo(out);
  std::stringstream bytes;
  out.save_to(bytes);
  auto restored = MakeReplay(config, {3}, 999);  // another seed: the RNG must come from the file
  torch::serialize::InputArchive in;
  in.load_from(bytes);
  ASSERT_TRUE(restored->LoadFrom(in).ok());

  for (int round = 0; round < 3; ++round) {
    auto a = replay->Sample(16, 0.6);
    auto b = restored->Sample(16, 0.6);
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_EQ(a->indices, b->indices);
    EXPECT_TRUE(torch::equal(a->weights, b->weights));
    EXPECT_TRUE(torch::equal(a->obs, b->obs));
    EXPECT_TRUE(torch::equal(a->next_obs, b->next_obs));
    EXPECT_TRUE(torch::equal(a->actions, b->actions));
    EXPECT_TRUE(torch::equal(a->discounts, b->discounts));
    ASSERT_TRUE(replay->Add(Filled({3}, round)).ok());
    ASSERT_TRUE(restored->Add(Filled({3}, round)).ok());
  }

  // A buffer of another capacity refuses the file, naming the field.
  config.capacity = 9;
  auto other = MakeReplay(config, {3});
  torch::serialize::InputArchive again;
  bytes.seekg(0);
  again.load_from(bytes);
  const absl::Status status = other->LoadFrom(again);
  EXPECT_EQ(status.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(std::string(status.message()).find("capacity"), std::string::npos);
}

}  // namespace
}  // namespace carnet::rl
