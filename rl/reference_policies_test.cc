#include "rl/reference_policies.h"

#include <string>

#include <gtest/gtest.h>

#include "core/testing.h"
#include "envs/driving_env.h"

namespace carnet::rl {
namespace {

using Json = nlohmann::json;

const auto* const kNoMujocoWarnings = ::testing::AddGlobalTestEnvironment(new FailOnMujocoWarnings);

envs::EnvConfig SmallEnv() {
  envs::EnvConfig config;
  config.width = config.height = 0;  // as a DQN config leaves it: the backbone's size
  config.max_steps = 60;
  config.traffic_vehicles = 2;
  return config;
}

const Json* Row(const Json& rows, const std::string& id) {
  for (const Json& r : rows.at("rows")) {
    if (r.at("id") == id) return &r;
  }
  return nullptr;
}

TEST(ReferencePoliciesTest, ThreeDriversOnTheGivenEpisodesWithTheResultsMetricKeys) {
  auto rows = EvaluateReferencePolicies(SmallEnv(), {11, 12}, 5);
  ASSERT_TRUE(rows.ok()) << rows.status();
  ASSERT_EQ(rows->at("rows").size(), 3u);
  for (const char* id : {"autopilot", "autopilot_classes", "random"}) {
    const Json* r = Row(*rows, id);
    ASSERT_NE(r, nullptr) << id;
    EXPECT_FALSE(r->at("model").get<std::string>().empty());
    const Json& e = r->at("evaluation");
    ASSERT_EQ(e.at("episodes").size(), 2u);
    EXPECT_EQ(e.at("episodes")[0].at("seed"), 11);
    EXPECT_EQ(e.at("episodes")[1].at("seed"), 12);
    const Json& m = r->at("metrics");
    EXPECT_EQ(m.at("mean_eval_reward"), e.at("mean_reward"));
    EXPECT_EQ(m.at("best_eval_reward"), e.at("mean_reward"));
    EXPECT_EQ(m.at("mean_length"), e.at("mean_length"));
    EXPECT_EQ(m.at("mean_route_completion"), e.at("mean_route_completion"));
    EXPECT_EQ(m.at("reward_out"), e.at("mean_terms").at("out"));
    EXPECT_EQ(m.at("reward_total"), e.at("mean_reward"));
    EXPECT_EQ(r->contains("seed"), std::string(id) == "random") << id;
  }
  EXPECT_EQ(Row(*rows, "random")->at("seed"), 5);
}

// The autopilot rows depend on the episodes alone; the random row on its seed.
TEST(ReferencePoliciesTest, DeterministicAndOnlyTheRandomRowFollowsItsSeed) {
  auto a = EvaluateReferencePolicies(SmallEnv(), {11, 12}, 5);
  auto b = EvaluateReferencePolicies(SmallEnv(), {11, 12}, 5);
  auto c = EvaluateReferencePolicies(SmallEnv(), {11, 12}, 6);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  EXPECT_EQ(a->dump(), b->dump());
  EXPECT_EQ(*Row(*a, "autopilot"), *Row(*c, "autopilot"));
  EXPECT_EQ(*Row(*a, "autopilot_classes"), *Row(*c, "autopilot_classes"));
  EXPECT_NE(Row(*a, "random")->at("evaluation"), Row(*c, "random")->at("evaluation"));
}

}  // namespace
}  // namespace carnet::rl
