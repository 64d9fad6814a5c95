#include "envs/driving_env.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <vector>

#include <mujoco/mujoco.h>

#include "core/testing.h"
#include "gtest/gtest.h"

namespace carnet::envs {
namespace {

// A MuJoCo warning means the simulation left its valid range: a failure here.
const auto* const kNoMujocoWarnings = ::testing::AddGlobalTestEnvironment(new FailOnMujocoWarnings);

int SensorIndex(const DrivingEnv& env, const std::string& name) {
  const auto& names = env.sensor_names();
  const auto it = std::find(names.begin(), names.end(), name);
  EXPECT_NE(it, names.end()) << name;
  return static_cast<int>(it - names.begin());
}

EnvConfig SmallConfig() {
  EnvConfig c;
  c.width = c.height = 64;
  return c;
}

TEST(RewardTest, TermsFollowSpec4) {
  RewardInput in;
  in.v_lon = 5;
  in.speed = 5;
  in.steer = 0;
  RewardTerms t = ComputeReward(in);
  EXPECT_DOUBLE_EQ(t.total, 5 - 0.1);
  EXPECT_DOUBLE_EQ(t.fast, 0);
  in.collision = true;
  in.out_of_lane = true;
  in.speed = 10;  // over 30 km/h
  in.steer = 0.2;
  t = ComputeReward(in);
  EXPECT_DOUBLE_EQ(t.collision, -200);
  EXPECT_DOUBLE_EQ(t.out, -40);
  EXPECT_DOUBLE_EQ(t.fast, -10 * 10 / (30 / 3.6));
  EXPECT_DOUBLE_EQ(t.steer, -5 * 0.04);
  EXPECT_DOUBLE_EQ(t.lateral, -0.2 * 0.2 * 100);
  EXPECT_DOUBLE_EQ(t.total, t.collision + t.speed + t.fast + t.out + t.steer + t.lateral - 0.1);
  in.steer = -0.2;  // the penalties do not depend on the side
  EXPECT_DOUBLE_EQ(ComputeReward(in).lateral, t.lateral);
}

TEST(DrivingEnvTest, SameSeedGivesBitwiseSameEpisode) {
  EnvConfig config = SmallConfig();
  config.cameras = {"front", "rear"};
  config.rgb = true;
  config.segmentation = true;
  config.appearance = "shifted";  // camera noise and blur included
  auto a = DrivingEnv::Create(config);
  auto b = DrivingEnv::Create(config);
  ASSERT_TRUE(a.ok() && b.ok()) << a.status();
  auto oa = (*a)->Reset(11), ob = (*b)->Reset(11);
  ASSERT_TRUE(oa.ok() && ob.ok());
  EXPECT_EQ(oa->gray, ob->gray);
  EXPECT_EQ(oa->sensors, ob->sensors);
  for (int i = 0; i < 25; ++i) {
    auto ra = (*a)->Step((*a)->AutopilotControls());
    auto rb = (*b)->Step((*b)->AutopilotControls());
    ASSERT_TRUE(ra.ok() && rb.ok());
    ASSERT_EQ(ra->observation.gray, rb->observation.gray) << "step " << i;
    ASSERT_EQ(ra->observation.rgb, rb->observation.rgb) << "step " << i;
    ASSERT_EQ(ra->observation.seg, rb->observation.seg) << "step " << i;
    ASSERT_EQ(ra->observation.sensors, rb->observation.sensors) << "step " << i;
    ASSERT_EQ(ra->reward, rb->reward);
    ASSERT_EQ(ra->info.x, rb->info.x);
    ASSERT_EQ(ra->info.y, rb->info.y);
    // The whole physical state, as MuJoCo's own determinism tests compare
    // mjData: positions, velocities, actuation, mocap (traffic), time.
    const mjModel* m = (*a)->world().model();
    const mjData* da = (*a)->world().data();
    const mjData* db = (*b)->world().data();
    ASSERT_EQ(da->time, db->time) << "step " << i;
    ASSERT_EQ(std::vector<mjtNum>(da->qpos, da->qpos + m->nq), std::vector<mjtNum>(db->qpos, db->qpos + m->nq))
        << "step " << i;
    ASSERT_EQ(std::vector<mjtNum>(da->qvel, da->qvel + m->nv), std::vector<mjtNum>(db->qvel, db->qvel + m->nv))
        << "step " << i;
    ASSERT_EQ(std::vector<mjtNum>(da->act, da->act + m->na), std::vector<mjtNum>(db->act, db->act + m->na));
    ASSERT_EQ(std::vector<mjtNum>(da->ctrl, da->ctrl + m->nu), std::vector<mjtNum>(db->ctrl, db->ctrl + m->nu));
    ASSERT_EQ(std::vector<mjtNum>(da->mocap_pos, da->mocap_pos + 3 * m->nmocap),
              std::vector<mjtNum>(db->mocap_pos, db->mocap_pos + 3 * m->nmocap))
        << "step " << i;
    ASSERT_EQ(std::vector<mjtNum>(da->mocap_quat, da->mocap_quat + 4 * m->nmocap),
              std::vector<mjtNum>(db->mocap_quat, db->mocap_quat + 4 * m->nmocap));
    ASSERT_EQ(std::vector<mjtNum>(da->qacc, da->qacc + m->nv), std::vector<mjtNum>(db->qacc, db->qacc + m->nv));
  }
  // Another seed: another route.
  auto oc = (*b)->Reset(12);
  ASSERT_TRUE(oc.ok());
  auto od = (*a)->Reset(11);
  ASSERT_TRUE(od.ok());
  EXPECT_NE((*a)->route(), (*b)->route());
  EXPECT_EQ(od->gray, oa->gray);  // a reset replays from the start
}

TEST(DrivingEnvTest, CamerasSeeTheStreetAndSegmentationMatchesGeometry) {
  EnvConfig config = SmallConfig();
  config.cameras = {"front", "left", "right", "rear"};
  config.rgb = true;
  config.segmentation = true;
  auto env = DrivingEnv::Create(config);
  ASSERT_TRUE(env.ok()) << env.status();
  auto obs = (*env)->Reset(3);
  ASSERT_TRUE(obs.ok());
  const int w = 64, h = 64;
  for (size_t c = 0; c < 4; ++c) {
    const std::vector<uint8_t>& g = obs->gray[c];
    double mean = 0, var = 0;
    for (uint8_t v : g) mean += v;
    mean /= g.size();
    for (uint8_t v : g) var += (v - mean) * (v - mean);
    EXPECT_GT(std::sqrt(var / g.size()), 8.0) << "camera " << config.cameras[c] << " is nearly constant";
    std::set<int> classes(obs->seg[c].begin(), obs->seg[c].end());
    EXPECT_GE(classes.size(), 3u) << config.cameras[c];
  }
  // Front view: the lower half is mostly road (and its markings).
  int road = 0, lower = 0;
  for (int y = h / 2; y < h; ++y) {
    for (int x = 0; x < w; ++x, ++lower) {
      const int cls = obs->seg[0][y * w + x];
      road += cls == 1 || cls == 2;
    }
  }
  EXPECT_GT(road, lower / 2);
  // Segmentation against ray casts through pixel centres of each camera.
  const World& world = (*env)->world();
  const mjModel* m = world.model();
  const mjData* d = world.data();
  int agree = 0, total = 0;
  for (size_t c = 0; c < 4; ++c) {
    const int cam = world.ego_camera(config.cameras[c]);
    const double t = std::tan(m->cam_fovy[cam] * M_PI / 360);
    const double* R = d->cam_xmat + 9 * cam;
    for (int y = 2; y < h; y += 6) {
      for (int x = 2; x < w; x += 6) {
        const double local[3] = {(2 * (x + 0.5) / w - 1) * t, (1 - 2 * (y + 0.5) / h) * t, -1};
        mjtNum dir[3];
        for (int i = 0; i < 3; ++i) dir[i] = R[3 * i] * local[0] + R[3 * i + 1] * local[1] + R[3 * i + 2] * local[2];
        int geom = -1;
        mj_ray(m, d, d->cam_xpos + 3 * cam, dir, nullptr, 1, -1, &geom);
        const int expected = geom < 0 ? 0 : world.geom_class()[geom];
        agree += obs->seg[c][y * w + x] == expected;
        ++total;
      }
    }
  }
  EXPECT_GT(agree, 0.95 * total) << agree << " of " << total;
}

TEST(DrivingEnvTest, RewardTermsOnHandBuiltSituations) {
  EnvConfig config = SmallConfig();
  config.render = false;
  config.traffic_vehicles = 0;
  auto env = DrivingEnv::Create(config);
  ASSERT_TRUE(env.ok());
  ASSERT_TRUE((*env)->Reset(5).ok());
  const World& world = (*env)->world();
  const Lane& first = world.town().graph.lanes[(*env)->route()[0]];
  const Vec2 p = first.points[4];
  const double yaw = std::atan2(first.points[5].y - p.y, first.points[5].x - p.x);

  // Over speed, going straight along the lane.
  ASSERT_TRUE((*env)->PlaceEgo(p.x, p.y, yaw, 12).ok());
  auto r = (*env)->Step({0.5, 0, 0});
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r->done) << r->info.done_reason;
  EXPECT_DOUBLE_EQ(r->info.reward.fast, -10 * r->info.speed / (30 / 3.6));
  EXPECT_GT(r->info.reward.speed, 10);  // v_lon: along the route
  EXPECT_DOUBLE_EQ(r->info.reward.steer, 0);
  EXPECT_DOUBLE_EQ(r->info.reward.collision, 0);

  // Steering at speed: -5 alpha^2 and the lateral term.
  ASSERT_TRUE((*env)->PlaceEgo(p.x, p.y, yaw, 6).ok());
  r = (*env)->Step({0.3, 0.2, 0});
  ASSERT_TRUE(r.ok());
  EXPECT_DOUBLE_EQ(r->info.reward.steer, -5 * 0.2 * 0.2);
  EXPECT_DOUBLE_EQ(r->info.reward.lateral, -0.2 * 0.2 * r->info.speed * r->info.speed);
  EXPECT_DOUBLE_EQ(r->info.reward.fast, 0);
  EXPECT_DOUBLE_EQ(r->observation.sensors[SensorIndex(**env, "steer")], 0.2f);

  // Out of lane: 2.5 m to the left of the lane centre.
  const Vec2 left{-std::sin(yaw), std::cos(yaw)};
  const Vec2 q = p + left * 2.5;
  ASSERT_TRUE((*env)->PlaceEgo(q.x, q.y, yaw, 3).ok());
  r = (*env)->Step({});
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->done);
  EXPECT_EQ(r->info.done_reason, "out_of_lane");
  EXPECT_DOUBLE_EQ(r->info.reward.out, -40);

  // Collision: driving into the nearest building.
  const StaticGeom* building = nullptr;
  for (const StaticGeom& g : world.town().geoms) {
    if (g.cls == kClassBuilding && (!building || std::hypot(g.x - p.x, g.y - p.y) < std::hypot(building->x - p.x, building->y - p.y))) building = &g;
  }
  ASSERT_NE(building, nullptr);
  // 0.3 m in front of its west face (the car is 4.5 m long), heading east, at 6 m/s.
  const double face = building->x - building->sx;
  ASSERT_TRUE((*env)->PlaceEgo(face - 2.25 - 0.3, building->y, 0, 6).ok());
  r = (*env)->Step({0, 0, 0});
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->done);
  EXPECT_EQ(r->info.done_reason, "collision");
  EXPECT_EQ(r->info.collided_with, "building");
  EXPECT_DOUBLE_EQ(r->info.reward.collision, -200);
  // The lidar ray straight ahead saw it first.
  auto obs = (*env)->PlaceEgo(face - 2.25 - 0.3, building->y, 0, 0);
  ASSERT_TRUE(obs.ok());
  EXPECT_NEAR(obs->sensors[SensorIndex(**env, "lidar_0")], 2.55, 0.01);
}

TEST(DrivingEnvTest, AutopilotCompletesRoutesAndStopsAtRedLights) {
  EnvConfig config = SmallConfig();
  config.render = false;
  config.route_min_length = 120;
  config.route_max_length = 250;
  config.max_steps = 700;
  auto env = DrivingEnv::Create(config);
  ASSERT_TRUE(env.ok()) << env.status();
  const int light_index = SensorIndex(**env, "traffic_light");
  int goals = 0, collisions = 0, red_waits = 0, violations = 0, traffic_violations = 0;
  const int routes = 6;
  for (uint64_t seed = 100; seed < 100 + routes; ++seed) {
    ASSERT_TRUE((*env)->Reset(seed).ok());
    StepInfo prev;
    StepResult r;
    do {
      auto step = (*env)->Step((*env)->AutopilotControls());
      ASSERT_TRUE(step.ok()) << step.status();
      r = *step;
      // Entering an intersection (street lane -> connector) while red.
      if (prev.lane >= 0 && r.info.lane != prev.lane && prev.lane_light == 3) ++violations;
      if (r.info.speed < 0.2 && r.observation.sensors[light_index] == 3) ++red_waits;
      traffic_violations += r.info.traffic_lane_violations;
      prev = r.info;
    } while (!r.done);
    goals += r.info.done_reason == "goal";
    collisions += r.info.done_reason == "collision";
    std::printf("route seed %lu: %s after %d steps %s at (%.1f, %.1f) speed %.2f\n", seed, r.info.done_reason.c_str(),
                r.info.step, r.info.collided_with.c_str(), r.info.x, r.info.y, r.info.speed);
  }
  std::printf("autopilot: %d/%d routes reached the goal, %d collisions, %d steps waiting at red\n", goals,
              routes, collisions, red_waits);
  EXPECT_GE(goals, routes - 1);
  EXPECT_EQ(collisions, 0);
  EXPECT_GT(red_waits, 0);
  EXPECT_EQ(violations, 0);
  EXPECT_EQ(traffic_violations, 0);
}

}  // namespace
}  // namespace carnet::envs
