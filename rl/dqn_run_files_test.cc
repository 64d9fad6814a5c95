#include "rl/dqn_run_files.h"

#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "rl/evaluation.h"

namespace carnet::rl {
namespace {

using Json = nlohmann::json;

Json CurveRow(int64_t step, double reward) {
  EvalSummary e;
  e.agent_step = step;
  e.mean.collision = -1;
  e.mean.constant = 0;
  e.mean.total = reward;
  e.mean_length = 12.5;
  e.mean_route_completion = 0.25;
  return EvalSummaryJson(e);
}

TEST(DqnRunFilesTest, CurveCsvHasOneRowPerEvaluationWithEveryTerm) {
  const std::string csv = CurveCsv({CurveRow(0, -1), CurveRow(20, 2.5)});
  EXPECT_EQ(csv,
            "agent_step,mean_reward,collision,speed,fast,out,steer,lateral,constant,total,mean_length,"
            "mean_route_completion\n"
            "0,-1.000000,-1.000000,0.000000,0.000000,0.000000,0.000000,0.000000,0.000000,-1.000000,12.500,0.250000\n"
            "20,2.500000,-1.000000,0.000000,0.000000,0.000000,0.000000,0.000000,0.000000,2.500000,12.500,0.250000\n");
}

TEST(DqnRunFilesTest, EpisodesCsv) {
  const Json row{{"episode", 0}, {"end_step", 30}, {"reward", 1.5}, {"length", 30}, {"done_reason", "step_limit"}};
  EXPECT_EQ(EpisodesCsv({row}), "episode,end_step,reward,length,done_reason\n0,30,1.500000,30,step_limit\n");
}

TEST(DqnRunFilesTest, MetricsRowsAreStageDqnWithTheAgentStepAsEpoch) {
  const std::vector<Json> rows = MetricsRows({CurveRow(40, 2.5)}, 5e-3);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].at("stage"), "dqn");
  EXPECT_EQ(rows[0].at("epoch"), 40);
  EXPECT_EQ(rows[0].at("val_metric"), 2.5);
  EXPECT_EQ(rows[0].at("lr"), 5e-3);
  EXPECT_TRUE(rows[0].at("train_loss").is_null());
  EXPECT_EQ(rows[0].at("reward_collision"), -1.0);
  EXPECT_EQ(rows[0].at("mean_route_completion"), 0.25);
}

TEST(DqnRunFilesTest, StripPngShowsCountFramesSideBySide) {
  const std::vector<std::vector<uint8_t>> frames(10, std::vector<uint8_t>(16 * 12, 128));
  const auto png = StripPng(frames, 16, 12, 4);
  ASSERT_TRUE(png.ok()) << png.status();
  const cv::Mat strip = cv::imdecode(std::vector<uint8_t>(png->begin(), png->end()), cv::IMREAD_COLOR);
  EXPECT_EQ(strip.rows, 12);
  EXPECT_EQ(strip.cols, 4 * 16 + 3 * 2);  // 2-pixel white separators
  EXPECT_FALSE(StripPng({}, 16, 12, 4).ok());
}

}  // namespace
}  // namespace carnet::rl
