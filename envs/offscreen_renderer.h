// Headless MuJoCo rendering: one OSMesa context and one mjrContext with an
// offscreen framebuffer, created once and reused for every frame. Shadows,
// reflections and the skybox are off by default: on llvmpipe they triple the
// cost of a frame (~28 ms vs ~10 ms at 256x256).
#ifndef CARNET_ENVS_OFFSCREEN_RENDERER_H_
#define CARNET_ENVS_OFFSCREEN_RENDERER_H_

#include <cstdint>
#include <memory>
#include <vector>

#include <mujoco/mujoco.h>

#include "absl/status/statusor.h"

namespace carnet::envs {

struct RenderOptions {
  int width = 256;   // largest image that will be rendered
  int height = 256;
  int max_geoms = 4000;
  bool shadows = false;
  bool reflections = false;
  bool skybox = false;
  bool fog = false;  // MuJoCo fog (visual/map fogstart..fogend): cheap haze
  // Scene geoms whose centre is farther than this from the camera (minus
  // their bounding radius) are dropped before drawing; <= 0 keeps all.
  double cull_distance = 0;
};

class OffscreenRenderer {
 public:
  // The model must allow an offscreen buffer of at least width x height
  // (<visual><global offwidth=".." offheight=".."/>).
  static absl::StatusOr<std::unique_ptr<OffscreenRenderer>> Create(const mjModel* model,
                                                                  const RenderOptions& options);
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  // Builds the scene for `d` once; the cameras rendered afterwards share it.
  void UpdateScene(mjData* d);

  // Renders model camera `camera_id` (top row first). `rgb` gets
  // height*width*3 bytes, `depth` (may be null) height*width metres.
  absl::Status Render(mjData* d, int camera_id, int width, int height, uint8_t* rgb,
                      float* depth);

  // Per-pixel model geom ids (-1: background) from MuJoCo's segid colours.
  absl::Status RenderGeomIds(mjData* d, int camera_id, int width, int height, int32_t* geom_ids);

  const RenderOptions& options() const { return options_; }

 private:
  OffscreenRenderer() = default;
  absl::Status Draw(mjData* d, int camera_id, int width, int height);

  const mjModel* model_ = nullptr;
  RenderOptions options_;
  struct Gl;
  std::unique_ptr<Gl> gl_;
  mjvScene scene_;
  mjvOption vopt_;
  mjrContext context_;
  bool scene_made_ = false;
  bool context_made_ = false;
  std::vector<mjvGeom> full_scene_;  // the uncullled geoms of the last UpdateScene
  int full_ngeom_ = 0;
  std::vector<uint8_t> rgb_scratch_;
  std::vector<float> depth_scratch_;
};

}  // namespace carnet::envs

#endif  // CARNET_ENVS_OFFSCREEN_RENDERER_H_
