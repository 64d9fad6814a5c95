#include "envs/recorder.h"

#include <cstdlib>
#include <vector>

#include "data/dataset.h"
#include "core/testing.h"
#include "gtest/gtest.h"

namespace carnet::envs {
namespace {

// A MuJoCo warning means the simulation left its valid range: a failure here.
const auto* const kNoMujocoWarnings = ::testing::AddGlobalTestEnvironment(new FailOnMujocoWarnings);

TEST(RecorderTest, StreamsEpisodesThatReplayBitwise) {
  RecordOptions options;
  options.env.width = options.env.height = 32;
  options.env.cameras = {"front", "rear"};
  options.env.segmentation = true;
  options.env.max_steps = 12;
  options.steps = 30;
  options.seed = 9;
  options.progress = false;
  options.out = TestTempDir("sim_dataset");
  auto summary = RecordDataset(options);
  ASSERT_TRUE(summary.ok()) << summary.status();
  EXPECT_EQ(summary->steps, 30);
  EXPECT_EQ(summary->episodes, 3);  // 12 + 12 + 6 steps
  EXPECT_EQ(summary->endings.at("step_limit"), 2);

  auto dataset = data::Dataset::Open(options.out);
  ASSERT_TRUE(dataset.ok()) << dataset.status();
  ASSERT_TRUE((*dataset)->VerifyAll().ok());
  EXPECT_EQ((*dataset)->LogLengths(), (std::vector<int64_t>{12, 12, 6}));
  const auto& sensors = (*dataset)->schema().sensors;
  ASSERT_GE(sensors.size(), 4u);
  EXPECT_EQ(sensors[0], "throttle");
  EXPECT_EQ(sensors[3], "speed");
  auto desired = (*dataset)->SensorIndex("desired_throttle");
  ASSERT_TRUE(desired.ok());

  // Replaying episode 1 gives the same frames, segmentation and sensors.
  auto env = DrivingEnv::Create(options.env);
  ASSERT_TRUE(env.ok());
  auto obs = (*env)->Reset(EpisodeSeed(options.seed, 1));
  ASSERT_TRUE(obs.ok());
  std::vector<uint8_t> gray(32 * 32), seg(32 * 32);
  std::vector<float> row(sensors.size());
  for (int step = 0; step < 12; ++step) {
    for (int cam = 0; cam < 2; ++cam) {
      ASSERT_TRUE((*dataset)->ReadGray(1, step, cam, gray.data()).ok());
      ASSERT_TRUE((*dataset)->ReadSeg(1, step, cam, seg.data()).ok());
      ASSERT_EQ(gray, obs->gray[cam]) << "step " << step;
      ASSERT_EQ(seg, obs->seg[cam]) << "step " << step;
    }
    ASSERT_TRUE((*dataset)->ReadSensors(1, step, row.data()).ok());
    const Controls c = (*env)->AutopilotControls();
    EXPECT_EQ(row[0], static_cast<float>(c.throttle));
    EXPECT_EQ(row[1], static_cast<float>(c.steer));
    EXPECT_EQ(row[2], static_cast<float>(c.brake));
    EXPECT_EQ(row[0], row[*desired]);  // the autopilot drove
    for (size_t k = 3; k < row.size(); ++k) EXPECT_EQ(row[k], obs->sensors[k]) << sensors[k];
    auto r = (*env)->Step(c);
    ASSERT_TRUE(r.ok());
    obs = r->observation;
  }
}

}  // namespace
}  // namespace carnet::envs
