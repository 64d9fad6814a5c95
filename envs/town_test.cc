#include "envs/town.h"

#include <functional>
#include <set>

#include "gmock/gmock.h"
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

// Values that once crashed the world build (//envs:town_fuzz) are refused by
// the parser, naming the file and field.
TEST(TownTest, OutOfRangeValuesAreRefused) {
  auto town = *LoadTownSpec("town01");
  auto message = [&](const std::function<void(TownSpec&)>& change) {
    TownSpec s = town;
    change(s);
    return std::string(ValidateTownSpec(s, "t.json").message());
  };
  EXPECT_EQ(message([](TownSpec& s) { s.lane_width = 1e300; }),
            "t.json: field \"lane_width\" is 1e+300, outside [2, 10]");
  EXPECT_EQ(message([](TownSpec& s) { s.cols = 100000; }), "t.json: field \"cols\" is 100000, outside [2, 30]");
  EXPECT_EQ(message([](TownSpec& s) { s.building_max_size = 1; }),
            "t.json: field \"building_max_size\" is 1, outside [8, 200]");
  EXPECT_EQ(message([](TownSpec& s) { s.removed = {{0, 0, 9, 0}}; }),
            "t.json: removed_streets entry {0,0,9,0} is outside the 4x4 grid");
  EXPECT_THAT(message([](TownSpec& s) { s.block = 30; s.intersection_margin = 20; }),
              ::testing::HasSubstr("leaves less than 10 m of street"));
  EXPECT_TRUE(ValidateTownSpec(town, "t.json").ok());
  const auto text = R"({"name":"x","cols":4,"rows":4,"block":60,"lane_width":1e300})";
  EXPECT_THAT(std::string(ParseTownSpec(text, "x.json").status().message()),
              ::testing::HasSubstr("x.json: field \"lane_width\""));
}

TEST(TownTest, SpecsAreStrictAboutKeys) {
  auto town = ParseTownSpec(R"({"name":"x","cols":3,"rows":3,"block":60,"lane_widht":3})", "t.json");
  ASSERT_FALSE(town.ok());
  EXPECT_NE(std::string(town.status().message()).find("t.json.lane_widht: unknown key"), std::string::npos)
      << town.status();
  town = ParseTownSpec(R"({"name":"x","cols":3,"rows":3,"block":60,
                           "curved_streets":[{"street":[0,0,1,0],"bend":2,"radius":1}]})", "t.json");
  ASSERT_FALSE(town.ok());
  EXPECT_NE(std::string(town.status().message()).find("t.json.curved_streets[0].radius: unknown key"),
            std::string::npos)
      << town.status();
  auto a = ParseAppearance(R"({"name":"x","sky":[0,0,0]})", "a.json");
  ASSERT_FALSE(a.ok());
  EXPECT_NE(std::string(a.status().message()).find("a.json.sky: unknown key"), std::string::npos) << a.status();
}

TEST(TownTest, TextThatIsNotJsonIsRefusedNamingTheFile) {
  const auto town = ParseTownSpec(R"({"name":"x",)", "t.json");
  ASSERT_FALSE(town.ok());
  EXPECT_EQ(town.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(town.status().message()), ::testing::StartsWith("t.json: not JSON: "));
  const auto appearance = ParseAppearance("[1, 2", "a.json");
  ASSERT_FALSE(appearance.ok());
  EXPECT_THAT(std::string(appearance.status().message()), ::testing::StartsWith("a.json: not JSON: "));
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
