#include "envs/road_graph.h"

#include <random>

#include "gtest/gtest.h"

namespace carnet::envs {
namespace {

TEST(RoadGraphTest, ResampleKeepsEndsAndSpacing) {
  const std::vector<Vec2> line = {{0, 0}, {10, 0}, {10, 5}};
  const std::vector<Vec2> r = Resample(line, 1.0);
  ASSERT_EQ(r.size(), 16u);
  EXPECT_DOUBLE_EQ(r.front().x, 0);
  EXPECT_DOUBLE_EQ(r.back().y, 5);
  EXPECT_NEAR(ArcLengths(r).back(), 15.0, 1e-9);
}

// Two lanes: east along y=0 then north along x=10.
RoadGraph LGraph() {
  RoadGraph g;
  Lane a;
  a.points = Resample({{0, 0}, {10, 0}}, 1.0);
  a.s = ArcLengths(a.points);
  a.street = 0;
  a.next = {1};
  Lane b;
  b.points = Resample({{10, 0}, {10, 10}}, 1.0);
  b.s = ArcLengths(b.points);
  b.street = 1;
  g.lanes = {a, b};
  return g;
}

TEST(RoadGraphTest, PathProjectionGivesSignedOffsetAndHeading) {
  const RoadGraph g = LGraph();
  const Path path(g, {0, 1});
  EXPECT_NEAR(path.length(), 20.0, 1e-9);
  ASSERT_EQ(path.points().size(), 21u);  // the shared corner point once
  const PathPose left = path.Project({4.0, 0.5});
  EXPECT_NEAR(left.s, 4.0, 1e-9);
  EXPECT_NEAR(left.offset, 0.5, 1e-9);  // to the left of travel
  EXPECT_NEAR(left.heading, 0.0, 1e-9);
  const PathPose right = path.Project({10.7, 6.0});
  EXPECT_NEAR(right.s, 16.0, 1e-9);
  EXPECT_NEAR(right.offset, -0.7, 1e-9);
  EXPECT_NEAR(right.heading, M_PI / 2, 1e-9);
  EXPECT_EQ(path.LaneIndexAt(15), 1);
  EXPECT_NEAR(path.PointAt(12).y, 2.0, 1e-9);
  EXPECT_NEAR(WrapAngle(3 * M_PI), M_PI, 1e-12);
}

TEST(RoadGraphTest, ShortestRouteFollowsNextLinks) {
  const RoadGraph g = LGraph();
  auto r = ShortestRoute(g, 0, 1);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(*r, (std::vector<int>{0, 1}));
  EXPECT_FALSE(ShortestRoute(g, 1, 0).ok());
  std::mt19937_64 rng(1);
  auto random = RandomRoute(g, rng, 0, 100);
  ASSERT_TRUE(random.ok());
  EXPECT_EQ(*random, (std::vector<int>{0, 1}));
}

}  // namespace
}  // namespace carnet::envs
