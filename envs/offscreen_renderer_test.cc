#include "envs/offscreen_renderer.h"

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "gtest/gtest.h"

namespace carnet::envs {
namespace {

// A grey floor, a red box 5 m in front of a camera at height 1 m.
constexpr char kScene[] = R"(
<mujoco>
  <visual><global offwidth="64" offheight="64"/></visual>
  <worldbody>
    <light pos="0 0 10" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="50 50 0.1" rgba="0.5 0.5 0.5 1"/>
    <geom name="box" type="box" pos="5 0 1" size="0.5 0.5 0.5" rgba="1 0 0 1"/>
    <camera name="cam" pos="0 0 1" xyaxes="0 -1 0 0 0 1"/>
  </worldbody>
</mujoco>)";

struct Scene {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  Scene() {
    mjVFS* vfs = new mjVFS;
    mj_defaultVFS(vfs);
    mj_makeEmptyFileVFS(vfs, "scene.xml", sizeof(kScene));
    std::memcpy(vfs->filedata[mj_findFileVFS(vfs, "scene.xml")], kScene, sizeof(kScene));
    char error[500] = "";
    m = mj_loadXML("scene.xml", vfs, error, sizeof(error));
    mj_deleteVFS(vfs);
    delete vfs;
    EXPECT_NE(m, nullptr) << error;
    d = mj_makeData(m);
    mj_forward(m, d);
  }
  ~Scene() {
    mj_deleteData(d);
    mj_deleteModel(m);
  }
};

TEST(OffscreenRendererTest, RendersBoxInFrontOfCamera) {
  Scene s;
  RenderOptions options;
  options.width = options.height = 64;
  auto renderer = OffscreenRenderer::Create(s.m, options);
  ASSERT_TRUE(renderer.ok()) << renderer.status();
  (*renderer)->UpdateScene(s.d);
  std::vector<uint8_t> rgb(64 * 64 * 3);
  std::vector<float> depth(64 * 64);
  ASSERT_TRUE((*renderer)->Render(s.d, 0, 64, 64, rgb.data(), depth.data()).ok());

  std::set<int> values(rgb.begin(), rgb.end());
  EXPECT_GT(values.size(), 3u) << "image is (nearly) constant";
  // Centre pixel: the red box face at 4.5 m.
  const int c = (32 * 64 + 32);
  EXPECT_GT(rgb[3 * c], 100);
  EXPECT_LT(rgb[3 * c + 1], rgb[3 * c] / 2);  // specular light adds a little G
  EXPECT_NEAR(depth[c], 4.5, 0.05);
  // Bottom row: the grey floor (R = G), nearer than the box.
  const int b = 63 * 64 + 32;
  EXPECT_NEAR(rgb[3 * b], rgb[3 * b + 1], 2);
  EXPECT_GT(rgb[3 * b], 20);
  EXPECT_LT(depth[b], 4.5);
  // Top row is the background (black without a skybox).
  EXPECT_EQ(rgb[3 * 32], 0);

  std::vector<int32_t> ids(64 * 64);
  ASSERT_TRUE((*renderer)->RenderGeomIds(s.d, 0, 64, 64, ids.data()).ok());
  EXPECT_EQ(ids[c], mj_name2id(s.m, mjOBJ_GEOM, "box"));
  EXPECT_EQ(ids[b], mj_name2id(s.m, mjOBJ_GEOM, "floor"));
  EXPECT_EQ(ids[32], -1);

  // Rendering is repeatable bit for bit, and again after a segmentation pass.
  std::vector<uint8_t> again(rgb.size());
  ASSERT_TRUE((*renderer)->Render(s.d, 0, 64, 64, again.data(), nullptr).ok());
  EXPECT_EQ(rgb, again);
}

// One thread per renderer: llvmpipe rasterises in the caller (the frames
// are the same bytes with its helper threads, at more CPU per frame).
TEST(OffscreenRendererTest, LlvmpipeRasterisesInTheCallingThread) {
  const char* before = std::getenv("LP_NUM_THREADS");
  const std::string expected = before != nullptr ? before : "0";
  Scene s;
  RenderOptions options;
  options.width = options.height = 32;
  ASSERT_TRUE(OffscreenRenderer::Create(s.m, options).ok());
  ASSERT_NE(std::getenv("LP_NUM_THREADS"), nullptr);
  EXPECT_EQ(std::string(std::getenv("LP_NUM_THREADS")), expected);
}

TEST(OffscreenRendererTest, RejectsTooLargeImagesAndBadCameras) {
  Scene s;
  RenderOptions options;
  options.width = options.height = 128;  // model allows 64x64
  EXPECT_FALSE(OffscreenRenderer::Create(s.m, options).ok());
  options.width = options.height = 32;
  auto renderer = OffscreenRenderer::Create(s.m, options);
  ASSERT_TRUE(renderer.ok());
  (*renderer)->UpdateScene(s.d);
  std::vector<uint8_t> rgb(64 * 64 * 3);
  EXPECT_FALSE((*renderer)->Render(s.d, 0, 64, 64, rgb.data(), nullptr).ok());
  EXPECT_FALSE((*renderer)->Render(s.d, 7, 32, 32, rgb.data(), nullptr).ok());
}

TEST(OffscreenRendererTest, TwoRenderersCoexist) {
  Scene s;
  RenderOptions options;
  options.width = options.height = 32;
  auto a = OffscreenRenderer::Create(s.m, options);
  auto b = OffscreenRenderer::Create(s.m, options);
  ASSERT_TRUE(a.ok() && b.ok());
  std::vector<uint8_t> ra(32 * 32 * 3), rb(32 * 32 * 3);
  (*a)->UpdateScene(s.d);
  (*b)->UpdateScene(s.d);
  ASSERT_TRUE((*a)->Render(s.d, 0, 32, 32, ra.data(), nullptr).ok());
  ASSERT_TRUE((*b)->Render(s.d, 0, 32, 32, rb.data(), nullptr).ok());
  EXPECT_EQ(ra, rb);
}

}  // namespace
}  // namespace carnet::envs
