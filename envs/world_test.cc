#include "envs/world.h"

#include <cstdlib>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "envs/offscreen_renderer.h"
#include "core/status_macros.h"
#include "core/testing.h"
#include "gtest/gtest.h"

namespace carnet::envs {
namespace {

// A MuJoCo warning means the simulation left its valid range: a failure here.
const auto* const kNoMujocoWarnings = ::testing::AddGlobalTestEnvironment(new FailOnMujocoWarnings);

// town01 (layout seed 0) under the default appearance.
absl::StatusOr<std::unique_ptr<World>> Town01World(const WorldOptions& options) {
  ASSIGN_OR_RETURN(TownSpec spec, LoadTownSpec("town01"));
  ASSIGN_OR_RETURN(Appearance appearance, LoadAppearance("default"));
  ASSIGN_OR_RETURN(Town town, BuildTown(spec, 0));
  return World::Create(std::move(town), std::move(appearance), options);
}

TEST(WorldTest, CompilesAndRendersFrontView) {
  WorldOptions options;
  options.image_width = options.image_height = 128;
  auto world = Town01World(options);
  ASSERT_TRUE(world.ok()) << world.status();
  World& w = **world;
  const Lane& lane = w.town().graph.lanes[0];
  const Vec2 p = lane.points[5], q = lane.points[6];
  w.ego().Place(w.model(), w.data(), p.x, p.y, std::atan2(q.y - p.y, q.x - p.x));
  mj_forward(w.model(), w.data());
  RenderOptions ro;
  ro.width = ro.height = 128;
  ro.skybox = true;
  ro.fog = true;
  auto r = OffscreenRenderer::Create(w.model(), ro);
  ASSERT_TRUE(r.ok()) << r.status();
  (*r)->UpdateScene(w.data());
  cv::Mat img(128, 128, CV_8UC3);
  ASSERT_TRUE((*r)->Render(w.data(), w.ego_camera("front"), 128, 128, img.data, nullptr).ok());
  std::vector<int32_t> ids(128 * 128);
  ASSERT_TRUE((*r)->RenderGeomIds(w.data(), w.ego_camera("front"), 128, 128, ids.data()).ok());
  // The pixel just below the centre of the front view is road.
  EXPECT_EQ(w.geom_class()[ids[100 * 128 + 64]], kClassRoad);
  if (const char* dir = std::getenv("TEST_UNDECLARED_OUTPUTS_DIR")) {
    cv::Mat bgr;
    cv::cvtColor(img, bgr, cv::COLOR_RGB2BGR);
    cv::imwrite(std::string(dir) + "/front.png", bgr);
  }
}

TEST(WorldTest, ContactsAreTheDeclaredPairsOnly) {
  WorldOptions options;
  options.num_traffic = 3;
  auto world = Town01World(options);
  ASSERT_TRUE(world.ok()) << world.status();
  const mjModel* m = (*world)->model();
  for (int g = 0; g < m->ngeom; ++g) {
    EXPECT_EQ(m->geom_contype[g] | m->geom_conaffinity[g], 0) << mj_id2name(m, mjOBJ_GEOM, g);
  }
  // Four wheels on the ground, the chassis against every solid and car.
  const std::vector<std::string> solids = TownSolidGeomNames((*world)->town());
  ASSERT_GT(solids.size(), 10u);
  ASSERT_EQ(m->npair, 4 + static_cast<int>(solids.size()) + 3);
  std::multiset<std::string> pairs;
  for (int p = 0; p < m->npair; ++p) {
    std::string a = mj_id2name(m, mjOBJ_GEOM, m->pair_geom1[p]), b = mj_id2name(m, mjOBJ_GEOM, m->pair_geom2[p]);
    if (a > b) std::swap(a, b);
    pairs.insert(a + "+" + b);
  }
  EXPECT_EQ(pairs.count("other_ground+veh_ego_wheel_fl"), 1u);
  EXPECT_EQ(pairs.count("other_ground+veh_ego_wheel_rr"), 1u);
  EXPECT_EQ(pairs.count("veh_ego_chassis+veh_traffic_2_chassis"), 1u);
  EXPECT_EQ(pairs.count(solids[0] + "+veh_ego_chassis"), 1u);
}

}  // namespace
}  // namespace carnet::envs
