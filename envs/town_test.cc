#include "envs/town.h"

#include <set>

#include "gtest/gtest.h"

namespace carnet::envs {
namespace {

TEST(TownTest, SpecsLoadAndErrorsNameTheField) {
  for (const char* name : {"town01", "town02"}) {
    auto spec = LoadTownSpec(name);
    ASSERT_TRUE(spec.ok()) << spec.status();
    EXPECT_EQ(spec->name, name);
  }
  for (const char* name : {"default", "shifted"}) {
    auto a = LoadAppearance(name);
    ASSERT_TRUE(a.ok()) << a.status();
  }
  auto bad = ParseTownSpec(R"({"name":"x","cols":"four","rows":3,"block":60})", "bad.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(std::string(bad.status().message()).find("cols"), std::string::npos);
  EXPECT_NE(std::string(bad.status().message()).find("bad.json"), std::string::npos);
  EXPECT_FALSE(LoadTownSpec("no_such_town").ok());
}

TEST(TownTest, SpecsAreStrictAboutKeys) {
  auto town = ParseTownSpec(R"({"name":"x","cols":3,"rows":3,"block":60,"lane_widht":3})", "t.json");
  ASSERT_FALSE(town.ok());
  EXPECT_NE(std::string(town.status().message()).find("t.json.lane_widht: unknown key"), std::string::npos)
      << town.status();
  town = ParseTownSpec(R"({"name":"x","cols":3,"rows":3,"block":60,
                           "curved_streets":[{"street":[0,0,1,0],"bend":2,"radius":1}]})", "t.json");
  ASSERT_FALSE(town.ok());
  EXPECT_NE(std::string(town.status().message()).find("curved_streets[].radius"), std::string::npos)
      << town.status();
  auto a = ParseAppearance(R"({"name":"x","sky":[0,0,0]})", "a.json");
  ASSERT_FALSE(a.ok());
  EXPECT_NE(std::string(a.status().message()).find("a.json.sky: unknown key"), std::string::npos) << a.status();
}

TEST(TownTest, Town01GridHasTwoLanesPerStreetAndConnectedLanes) {
  auto spec = LoadTownSpec("town01");
  ASSERT_TRUE(spec.ok());
  auto town = BuildTown(*spec, 7);
  ASSERT_TRUE(town.ok()) << town.status();
  // 4x4 grid: 24 streets, 48 street lanes; lights at the 12 nodes of degree >= 3.
  int street_lanes = 0;
  for (const Lane& l : town->graph.lanes) street_lanes += l.street >= 0;
  EXPECT_EQ(street_lanes, 48);
  EXPECT_EQ(town->lights.size(), 12u);
  // Every lane can be left and every street lane reaches every other.
  for (size_t i = 0; i < town->graph.lanes.size(); ++i) EXPECT_FALSE(town->graph.lanes[i].next.empty()) << i;
  for (int b = 0; b < 48; b += 7) EXPECT_TRUE(ShortestRoute(town->graph, 0, b).ok()) << b;
  // Lanes drive on the right: lane 0 runs east along y = 0, at y = -lane_width/2.
  const Lane& l0 = town->graph.lanes[0];
  EXPECT_NEAR(l0.points[3].y, -spec->lane_width / 2, 1e-6);
  EXPECT_GT(l0.points.back().x, l0.points.front().x);
  // Buildings never overlap the road.
  int buildings = 0;
  for (const StaticGeom& g : town->geoms) {
    if (g.cls != kClassBuilding) continue;
    ++buildings;
    for (const Lane& l : town->graph.lanes) {
      for (const Vec2& p : l.points) {
        EXPECT_FALSE(std::abs(p.x - g.x) < g.sx + 2 && std::abs(p.y - g.y) < g.sy + 2);
      }
    }
  }
  EXPECT_GT(buildings, 30);
}

TEST(TownTest, SameSeedSameLayoutOtherSeedOtherBuildings) {
  auto spec = LoadTownSpec("town02");
  ASSERT_TRUE(spec.ok());
  auto a = BuildTown(*spec, 1), b = BuildTown(*spec, 1), c = BuildTown(*spec, 2);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok()) << a.status();
  auto appearance = LoadAppearance("default");
  ASSERT_TRUE(appearance.ok());
  EXPECT_EQ(TownWorldXml(*a, *appearance), TownWorldXml(*b, *appearance));
  EXPECT_NE(TownWorldXml(*a, *appearance), TownWorldXml(*c, *appearance));
  // The curved street bends: some lane point lies well off the grid lines.
  double max_off = 0;
  for (const Lane& l : a->graph.lanes) {
    for (const Vec2& p : l.points) {
      const double dx = std::abs(std::remainder(p.x, spec->block)), dy = std::abs(std::remainder(p.y, spec->block));
      max_off = std::max(max_off, std::min(dx, dy));
    }
  }
  EXPECT_GT(max_off, 6.0);
  EXPECT_EQ(ClassOfGeomName("bldg_3"), kClassBuilding);
  EXPECT_EQ(ClassOfGeomName("light_lamp_0_1"), kClassTrafficLight);
  EXPECT_EQ(ClassOfGeomName("other_ground"), kClassOther);
}

}  // namespace
}  // namespace carnet::envs
