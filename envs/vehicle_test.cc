#include "envs/vehicle.h"

#include <cmath>

#include "envs/world.h"
#include "core/testing.h"
#include "gtest/gtest.h"

namespace carnet::envs {
namespace {

// A MuJoCo warning means the simulation left its valid range: a failure here.
const auto* const kNoMujocoWarnings = ::testing::AddGlobalTestEnvironment(new FailOnMujocoWarnings);

TEST(VehicleTest, ActionsMapAsInSpec4) {
  // acc = [-3,0,3][a/3], steer = [-0.2,0,0.2][a%3].
  EXPECT_EQ(ActionToControls(0), (Controls{0, -0.2, 0.375}));
  EXPECT_EQ(ActionToControls(1), (Controls{0, 0, 0.375}));
  EXPECT_EQ(ActionToControls(2), (Controls{0, 0.2, 0.375}));
  EXPECT_EQ(ActionToControls(4), (Controls{0, 0, 0}));
  EXPECT_EQ(ActionToControls(6), (Controls{1, -0.2, 0}));
  EXPECT_EQ(ActionToControls(8), (Controls{1, 0.2, 0}));
  EXPECT_EQ(ClampControls({2, -3, -1}), (Controls{1, -1, 0}));
}

class VehicleDynamicsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto spec = LoadTownSpec("town01");
    auto appearance = LoadAppearance("default");
    ASSERT_TRUE(spec.ok() && appearance.ok());
    auto town = BuildTown(*spec, 0);
    ASSERT_TRUE(town.ok());
    WorldOptions o;
    o.num_traffic = 0;
    o.image_width = o.image_height = 16;
    auto w = World::Create(*town, *appearance, o);
    ASSERT_TRUE(w.ok()) << w.status();
    world_ = std::move(*w);
    // On the street y = 0 heading east (+x), far from buildings.
    world_->ego().Place(world_->model(), world_->data(), 15, -1.75, 0);
    mj_forward(world_->model(), world_->data());
  }
  void Drive(const Controls& c, double seconds) {
    for (int i = 0; i < std::lround(seconds / world_->model()->opt.timestep); ++i) {
      world_->ego().Apply(world_->model(), world_->data(), c);
      mj_step(world_->model(), world_->data());
    }
  }
  std::unique_ptr<World> world_;
};

TEST_F(VehicleDynamicsTest, ThrottleAcceleratesBrakeStopsSteerTurns) {
  const EgoVehicle& ego = world_->ego();
  mjData* d = world_->data();
  Drive({}, 0.5);  // settle on the wheels
  EXPECT_NEAR(ego.forward_speed(d), 0, 0.05);
  EXPECT_NEAR(d->xpos[3 * ego.body() + 2], ego.params().wheel_radius + 0.1, 0.05);
  Drive({1, 0, 0}, 2.0);
  const double v = ego.forward_speed(d);
  // Full throttle: about 4 m/s^2 falling off with speed.
  EXPECT_GT(v, 5.0);
  EXPECT_LT(v, 9.0);
  EXPECT_NEAR(ego.y(d), -1.75, 0.1);  // straight
  EXPECT_NEAR(ego.yaw(d), 0, 0.02);
  const double x0 = ego.x(d);
  Drive({0, 0, 1}, 2.0);
  EXPECT_LT(std::abs(ego.forward_speed(d)), 0.2);
  // Stopping distance of v^2 / (2 * 8 m/s^2), with some slack for the ramp.
  EXPECT_LT(ego.x(d) - x0, v * v / (2 * 8.0) + 1.5);
  // Positive steer turns right (clockwise: yaw decreases).
  Drive({0.4, 0.5, 0}, 2.0);
  EXPECT_LT(ego.yaw(d), -0.2);
  EXPECT_LT(ego.y(d), -1.8);
}

}  // namespace
}  // namespace carnet::envs
