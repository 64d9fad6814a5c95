#include "envs/autopilot.h"

#include <cmath>

#include "gtest/gtest.h"

namespace carnet::envs {
namespace {

// A kinematic bicycle driven by the autopilot along a straight 200 m path.
struct Bicycle {
  Vec2 pos;
  double yaw = 0, speed = 0;
  void Step(const Controls& c, double dt) {
    const double accel = 4.0 * c.throttle - 8.0 * c.brake;
    speed = std::max(0.0, speed + accel * dt);
    const double wheel = -c.steer * 0.6;
    yaw += speed / 2.7 * std::tan(wheel) * dt;
    pos = pos + Vec2{std::cos(yaw), std::sin(yaw)} * (speed * dt);
  }
};

TEST(AutopilotTest, ConvergesToThePathAndStopsAtTheStopPoint) {
  RoadGraph g;
  Lane lane;
  lane.points = Resample({{0, 0}, {200, 0}}, 1.0);
  lane.s = ArcLengths(lane.points);
  lane.street = 0;
  g.lanes = {lane};
  const Path path(g, {0});
  AutopilotParams p;
  Autopilot ap(p, 2.7, 0.6);
  ap.Reset();
  Bicycle car;
  car.pos = {0, 1.2};  // starts 1.2 m left of the path
  double last_steer = 0, max_steer_change = 0;
  for (int i = 0; i < 300; ++i) {
    AutopilotInput in;
    in.path = &path;
    in.pose = path.Project(car.pos);
    in.pos = car.pos;
    in.yaw = car.yaw;
    in.speed = car.speed;
    in.stop_distance = 120 - in.pose.s;  // a red light at s = 120
    const Controls c = ap.Step(in);
    max_steer_change = std::max(max_steer_change, std::abs(c.steer - last_steer));
    last_steer = c.steer;
    EXPECT_FALSE(c.throttle > 0 && c.brake > 0);
    car.Step(c, 0.1);
    if (i == 150) {
      EXPECT_NEAR(path.Project(car.pos).offset, 0, 0.1);
      EXPECT_NEAR(car.speed, p.cruise_speed, 0.5);
    }
  }
  EXPECT_NEAR(car.speed, 0, 0.05);
  EXPECT_LT(car.pos.x, 120.0);
  EXPECT_GT(car.pos.x, 120.0 - p.stop_margin - 3.0);
  EXPECT_LE(max_steer_change, p.steer_rate + 1e-9);  // smooth
}

}  // namespace
}  // namespace carnet::envs
