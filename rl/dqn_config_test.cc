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

// Every key set away from its default lands in its own member.
TEST(DqnTrainingConfigTest, EveryKeyReachesItsMember) {
  auto c = ParseDqnTrainingConfig(Json::parse(R"({
      "seed": 7, "threads": 2, "total_steps": 1000, "checkpoint_period": 11, "warm_start": true,
      "strip_frames": 3, "eval": {"period": 13, "seeds": [5, 6]}, "window": {"frames": 4, "delta": 2},
      "env": {"town": "t", "appearance": "a", "layout_seed": 9, "size": 64, "max_steps": 17,
              "traffic_vehicles": 3},
      "dqn": {"hidden": [8, 4], "learning_rate": 0.25, "batch_size": 19, "n_step": 3, "gamma": 0.5,
              "learning_starts": 23, "train_period": 2, "target_update_period": 29, "huber": false,
              "double_q": false, "grad_clip_norm": 0.75, "epsilon_start": 0.875, "epsilon_end": 0.125,
              "exploration_fraction": 0.5},
      "replay": {"capacity": 31, "alpha": 0.375, "beta_start": 0.625, "beta_end": 0.9375,
                 "priority_epsilon": 0.001, "storage": "float32"}})"),
                                  "all.json");
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->seed, 7u);
  EXPECT_EQ(c->threads, 2);
  EXPECT_EQ(c->total_steps, 1000);
  EXPECT_EQ(c->checkpoint_period, 11);
  EXPECT_TRUE(c->warm_start);
  EXPECT_EQ(c->strip_frames, 3);
  EXPECT_EQ(c->eval_period, 13);
  EXPECT_EQ(c->eval_seeds, (std::vector<uint64_t>{5, 6}));
  EXPECT_EQ(c->window.frames, 4);
  EXPECT_EQ(c->window.delta, 2);
  EXPECT_EQ(c->env.town, "t");
  EXPECT_EQ(c->env.appearance, "a");
  EXPECT_EQ(c->env.layout_seed, 9u);
  EXPECT_EQ(c->env.width, 64);
  EXPECT_EQ(c->env.height, 64);
  EXPECT_EQ(c->env.max_steps, 17);
  EXPECT_EQ(c->env.traffic_vehicles, 3);
  EXPECT_EQ(c->dqn.hidden, (std::vector<int64_t>{8, 4}));
  EXPECT_EQ(c->dqn.learning_rate, 0.25);
  EXPECT_EQ(c->dqn.batch_size, 19);
  EXPECT_EQ(c->dqn.n_step, 3);
  EXPECT_EQ(c->dqn.gamma, 0.5);
  EXPECT_EQ(c->dqn.learning_starts, 23);
  EXPECT_EQ(c->dqn.train_period, 2);
  EXPECT_EQ(c->dqn.target_update_period, 29);
  EXPECT_FALSE(c->dqn.huber);
  EXPECT_FALSE(c->dqn.double_q);
  EXPECT_EQ(c->dqn.grad_clip_norm, 0.75);
  EXPECT_EQ(c->dqn.epsilon_start, 0.875);
  EXPECT_EQ(c->dqn.epsilon_end, 0.125);
  EXPECT_EQ(c->dqn.epsilon_decay_steps, 500);  // 0.5 of 1000 steps
  EXPECT_EQ(c->dqn.replay.capacity, 31);
  EXPECT_EQ(c->dqn.replay.alpha, 0.375);
  EXPECT_EQ(c->dqn.replay.beta_start, 0.625);
  EXPECT_EQ(c->dqn.replay.beta_end, 0.9375);
  EXPECT_EQ(c->dqn.replay.beta_anneal_steps, 1000);
  EXPECT_EQ(c->dqn.replay.priority_epsilon, 0.001);
  EXPECT_EQ(c->dqn.replay.storage, ObsStorage::kFloat32);

  for (const char* bad : {R"({"threads": 0})", R"({"env": {"size": -1}})", R"({"dqn": {"exploration_fraction": 2}})",
                          R"({"total_steps": 0})", R"({"env": {"max_steps": 0}})"}) {
    EXPECT_FALSE(ParseDqnTrainingConfig(Json::parse(bad), "x.json").ok()) << bad;
  }
  auto bad = ParseDqnTrainingConfig(Json::parse(R"({"threads": 0})"), "x.json");
  EXPECT_EQ(bad.status().message(), "x.json: threads: must be >= 1");
}

// The defaults document is part of every DQN run's hash (run.json "config"):
// pinned, so that a refactoring of how it is written cannot move a hash.
TEST(DqnTrainingConfigTest, DefaultsDocumentIsPinned) {
  EXPECT_EQ(DqnTrainingDefaults().dump(),
            R"({"checkpoint_period":5000,"dqn":{"batch_size":64,"double_q":true,"epsilon_end":0.02,)"
            R"("epsilon_start":1.0,"exploration_fraction":0.1,"gamma":0.99,"grad_clip_norm":10.0,)"
            R"("hidden":{"$array_of":"integer","default":[128,128,64]},"huber":true,"learning_rate":0.005,)"
            R"("learning_starts":1000,"n_step":1,"target_update_period":500,"train_period":1},)"
            R"("env":{"appearance":"default","layout_seed":0,"max_steps":1000,"size":0,"town":"town01",)"
            R"("traffic_vehicles":-1},"eval":{"period":25000,"seeds":{"$array_of":"integer",)"
            R"("default":[9001,9002,9003,9004,9005]}},"replay":{"alpha":0.6,"beta_end":1.0,"beta_start":0.4,)"
            R"("capacity":5000,"priority_epsilon":1e-06,"storage":"float16"},"seed":1,"strip_frames":8,)"
            R"("threads":1,"total_steps":500000,"warm_start":false,"window":{"delta":4,"frames":5}})");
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
    if (std::string(profile) != "smoke") {  // the paper's budget and Table VII
      EXPECT_EQ(parsed->total_steps, 500000) << profile;
      EXPECT_EQ(parsed->dqn.replay.capacity, 5000) << profile;
      EXPECT_EQ(parsed->dqn.batch_size, 64) << profile;
      EXPECT_EQ(parsed->dqn.n_step, 1) << profile;
      EXPECT_EQ(parsed->dqn.replay.beta_start, 0.4) << profile;
      EXPECT_EQ(parsed->dqn.replay.beta_end, 1.0) << profile;
      EXPECT_EQ(parsed->dqn.replay.beta_anneal_steps, 500000) << profile;
      EXPECT_EQ(parsed->eval_period, 25000) << profile;
    }
    if (std::string(profile) == "cpu") {
      EXPECT_EQ(parsed->eval_seeds.size(), 20u);
      EXPECT_EQ(parsed->env.max_steps, 400);
    }
  }
}

}  // namespace
}  // namespace carnet::rl
