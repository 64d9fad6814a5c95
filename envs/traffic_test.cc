#include "envs/traffic.h"

#include "gtest/gtest.h"

namespace carnet::envs {
namespace {

TEST(TrafficLightsTest, GroupsAlternateThroughGreenYellowRed) {
  auto spec = LoadTownSpec("town01");
  ASSERT_TRUE(spec.ok());
  auto town = BuildTown(*spec, 0);
  ASSERT_TRUE(town.ok());
  TrafficLights lights(&*town);
  std::mt19937_64 rng(3);
  lights.Reset(rng);
  const double cycle = 2 * (spec->light_green_s + spec->light_yellow_s + spec->light_all_red_s);
  int green = 0, yellow = 0, red = 0;
  for (double t = 0; t < cycle; t += 0.1) {
    const LightState a = lights.State(0, 0, t), b = lights.State(0, 1, t);
    EXPECT_FALSE(a != kLightRed && b != kLightRed) << "both directions open at t=" << t;
    green += a == kLightGreen;
    yellow += a == kLightYellow;
    red += a == kLightRed;
    EXPECT_EQ(lights.State(0, 0, t), lights.State(0, 0, t + cycle));
  }
  EXPECT_NEAR(green * 0.1, spec->light_green_s, 0.15);
  EXPECT_NEAR(yellow * 0.1, spec->light_yellow_s, 0.15);
  EXPECT_NEAR(red * 0.1, cycle - spec->light_green_s - spec->light_yellow_s, 0.15);
}

TEST(TrafficTest, CarsKeepDistanceAndNeverEnterOnRed) {
  auto spec = LoadTownSpec("town01");
  ASSERT_TRUE(spec.ok());
  auto town = BuildTown(*spec, 0);
  ASSERT_TRUE(town.ok());
  TrafficLights lights(&*town);
  Traffic traffic(&*town, 10);
  std::mt19937_64 rng(5);
  lights.Reset(rng);
  Agent ego;
  ego.pos = {-500, -500};
  traffic.Reset(rng, ego.pos);
  ASSERT_EQ(traffic.cars().size(), 10u);
  double travelled = 0, min_gap = 1e9;
  int red_stops = 0;
  for (int step = 1; step <= 1200; ++step) {
    const std::vector<TrafficCar> before = traffic.cars();
    const double t = step * 0.1;
    traffic.Step(0.1, t, lights, ego);
    for (size_t i = 0; i < before.size(); ++i) {
      const TrafficCar& now = traffic.cars()[i];
      travelled += now.speed * 0.1;
      if (now.lane != before[i].lane && town->graph.lanes[before[i].lane].street >= 0) {
        EXPECT_NE(lights.LaneState(before[i].lane, t - 0.1), kLightRed) << "car " << i << " ran a red light";
      }
      if (now.speed < 0.1 && lights.LaneState(now.lane, t) == kLightRed) ++red_stops;
      for (size_t j = i + 1; j < before.size(); ++j) {
        const TrafficCar& o = traffic.cars()[j];
        if (o.lane == now.lane) min_gap = std::min(min_gap, std::abs(o.s - now.s));
      }
    }
  }
  EXPECT_GT(travelled, 10 * 300.0);  // they drive (2 minutes, 10 cars)
  EXPECT_GT(red_stops, 0);
  EXPECT_GT(min_gap, 4.5);  // no two cars overlap on a lane
}

}  // namespace
}  // namespace carnet::envs
