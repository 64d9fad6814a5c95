#include "rl/dqn_config.h"

#include <string>

#include <gtest/gtest.h>

#include "core/atomic_file.h"

namespace carnet::rl {
namespace {

TEST(DqnTrainingConfigTest, DefaultsAreSpec4AndErrorsNameTheKey) {
  auto config = ParseDqnTrainingConfig(Json::object(), "defaults");
  ASSERT_TRUE(config.ok()) << config.status();
  EXPECT_EQ(config->total_steps, 500000);
  EXPECT_EQ(config->dqn.replay.capacity, 5000);
  EXPECT_EQ(config->dqn.learning_rate, 5e-3);
  EXPECT_EQ(config->dqn.batch_size, 64);
  EXPECT_EQ(config->dqn.n_step, 1);
  EXPECT_EQ(config->dqn.replay.alpha, 0.6);
  EXPECT_EQ(config->dqn.replay.beta_start, 0.4);
  EXPECT_EQ(config->dqn.replay.beta_end, 1.0);
  EXPECT_EQ(config->dqn.replay.beta_anneal_steps, 500000);
  EXPECT_EQ(config->dqn.epsilon_decay_steps, 50000);
  EXPECT_EQ(config->dqn.replay.storage, ObsStorage::kFloat16);
  EXPECT_EQ(config->window.frames, 5);
  EXPECT_EQ(config->window.delta, 4);

  auto bad = ParseDqnTrainingConfig(Json::parse(R"({"dqn": {"lr": 1}})"), "x.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("x.json.dqn.lr: unknown key"), std::string::npos) << bad.status();
  bad = ParseDqnTrainingConfig(Json::parse(R"({"eval": {"seeds": []}})"), "x.json");
  EXPECT_NE(bad.status().message().find("eval.seeds"), std::string::npos) << bad.status();
  bad = ParseDqnTrainingConfig(Json::parse(R"({"replay": {"storage": "uint8"}})"), "x.json");
  EXPECT_NE(bad.status().message().find("replay.storage"), std::string::npos) << bad.status();
}

TEST(DqnTrainingConfigTest, EveryProfileOfTheRlRewardExperimentIsAValidConfig) {
  auto text = ReadFile("experiments/specs/rl_reward.json");
  ASSERT_TRUE(text.ok()) << text.status();
  const Json spec = Json::parse(*text);
  for (const char* profile : {"smoke", "cpu", "paper"}) {
    Json config = spec.at("dqn").at("config");
    const Json& p = spec.at("profiles").at(profile);
    if (p.contains("dqn")) config.merge_patch(p.at("dqn").at("config"));
    auto parsed = ParseDqnTrainingConfig(config, profile);
    ASSERT_TRUE(parsed.ok()) << parsed.status();
    EXPECT_EQ(parsed->dqn.replay.alpha, 0.6) << profile;
    EXPECT_EQ(parsed->dqn.learning_rate, 5e-3) << profile;
    if (std::string(profile) == "paper") {
      EXPECT_EQ(parsed->total_steps, 500000);
      EXPECT_EQ(parsed->dqn.replay.capacity, 5000);
      EXPECT_EQ(parsed->dqn.batch_size, 64);
    }
  }
}

}  // namespace
}  // namespace carnet::rl
