#include "envs/offscreen_renderer.h"

#include <GL/osmesa.h>

#include <cmath>
#include <cstdlib>
#include <cstring>

#include "absl/strings/str_cat.h"

namespace carnet::envs {

struct OffscreenRenderer::Gl {
  OSMesaContext context = nullptr;
  std::vector<uint8_t> buffer;  // OSMesa's default framebuffer (unused: we draw offscreen)
  int width = 0, height = 0;
  ~Gl() {
    if (context != nullptr) OSMesaDestroyContext(context);
  }
  bool MakeCurrent() {
    return OSMesaMakeCurrent(context, buffer.data(), GL_UNSIGNED_BYTE, width, height) == GL_TRUE;
  }
};

absl::StatusOr<std::unique_ptr<OffscreenRenderer>> OffscreenRenderer::Create(
    const mjModel* model, const RenderOptions& options) {
  if (model == nullptr) return absl::InvalidArgumentError("OffscreenRenderer: null model");
  if (options.width <= 0 || options.height <= 0) {
    return absl::InvalidArgumentError(absl::StrCat("OffscreenRenderer: bad size ", options.width,
                                                   "x", options.height));
  }
  if (model->vis.global.offwidth < options.width ||
      model->vis.global.offheight < options.height) {
    return absl::InvalidArgumentError(absl::StrCat(
        "OffscreenRenderer: model offscreen buffer ", model->vis.global.offwidth, "x",
        model->vis.global.offheight, " is smaller than the requested ", options.width, "x",
        options.height, " (set <visual><global offwidth offheight/>)"));
  }
  std::unique_ptr<OffscreenRenderer> r(new OffscreenRenderer());
  r->model_ = model;
  r->options_ = options;
  r->gl_ = std::make_unique<Gl>();
  // llvmpipe rasterises in the calling thread unless told otherwise: its
  // helper threads cost more CPU than they save on frames this small (a
  // dqn_driving step: 2.3 -> 1.7 CPU ms of simulator), and a job's core is
  // its own. The frames are the same bytes either way. An LP_NUM_THREADS
  // already set wins; llvmpipe reads it when the first context is made.
  setenv("LP_NUM_THREADS", "0", /*overwrite=*/0);
  r->gl_->context = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr);
  if (r->gl_->context == nullptr) {
    return absl::InternalError("OffscreenRenderer: OSMesaCreateContextExt failed");
  }
  r->gl_->width = options.width;
  r->gl_->height = options.height;
  r->gl_->buffer.resize(static_cast<size_t>(options.width) * options.height * 4);
  if (!r->gl_->MakeCurrent()) return absl::InternalError("OffscreenRenderer: OSMesaMakeCurrent failed");

  mjv_defaultOption(&r->vopt_);
  mjv_defaultScene(&r->scene_);
  mjv_makeScene(model, &r->scene_, options.max_geoms);
  r->scene_made_ = true;
  mjr_defaultContext(&r->context_);
  mjr_makeContext(model, &r->context_, mjFONTSCALE_50);
  r->context_made_ = true;
  mjr_setBuffer(mjFB_OFFSCREEN, &r->context_);
  if (r->context_.currentBuffer != mjFB_OFFSCREEN) {
    return absl::InternalError("OffscreenRenderer: offscreen framebuffer not available");
  }
  r->full_scene_.resize(options.max_geoms);
  r->rgb_scratch_.resize(static_cast<size_t>(options.width) * options.height * 3);
  r->depth_scratch_.resize(static_cast<size_t>(options.width) * options.height);
  return r;
}

OffscreenRenderer::~OffscreenRenderer() {
  if (gl_ != nullptr && gl_->context != nullptr) gl_->MakeCurrent();
  if (context_made_) mjr_freeContext(&context_);
  if (scene_made_) mjv_freeScene(&scene_);
}

void OffscreenRenderer::UpdateScene(mjData* d) {
  mjvCamera cam;
  mjv_defaultCamera(&cam);
  mjv_updateScene(model_, d, &vopt_, nullptr, &cam, mjCAT_ALL, &scene_);
  full_ngeom_ = scene_.ngeom;
  std::memcpy(full_scene_.data(), scene_.geoms, sizeof(mjvGeom) * full_ngeom_);
}

absl::Status OffscreenRenderer::Draw(mjData* d, int camera_id, int width, int height) {
  if (camera_id < 0 || camera_id >= model_->ncam) {
    return absl::InvalidArgumentError(absl::StrCat("OffscreenRenderer: camera id ", camera_id,
                                                   " not in [0, ", model_->ncam, ")"));
  }
  if (width <= 0 || height <= 0 || width > options_.width || height > options_.height) {
    return absl::InvalidArgumentError(absl::StrCat("OffscreenRenderer: image ", width, "x", height,
                                                   " exceeds the renderer's ", options_.width,
                                                   "x", options_.height));
  }
  if (!gl_->MakeCurrent()) return absl::InternalError("OffscreenRenderer: OSMesaMakeCurrent failed");
  mjr_setBuffer(mjFB_OFFSCREEN, &context_);
  mjvCamera cam;
  mjv_defaultCamera(&cam);
  cam.type = mjCAMERA_FIXED;
  cam.fixedcamid = camera_id;
  mjv_updateCamera(model_, d, &cam, &scene_);

  // Cull from the full geom list: llvmpipe pays per geom, MuJoCo does no
  // frustum culling of its own.
  const float* eye = scene_.camera[0].pos;
  const float* fwd = scene_.camera[0].forward;
  const double cull = options_.cull_distance;
  // Half-angle of the cone around the view direction that holds the frustum.
  const double tan_half = std::tan(model_->cam_fovy[camera_id] * M_PI / 360.0);
  const double aspect = static_cast<double>(width) / height;
  const double half_cone = std::atan(tan_half * std::sqrt(1 + aspect * aspect));
  int n = 0;
  for (int i = 0; i < full_ngeom_; ++i) {
    const mjvGeom& g = full_scene_[i];
    if (cull > 0 && g.type != mjGEOM_MESH) {  // meshes here are merged town-wide decoration
      const double dx = g.pos[0] - eye[0], dy = g.pos[1] - eye[1], dz = g.pos[2] - eye[2];
      const double radius = std::sqrt(g.size[0] * g.size[0] + g.size[1] * g.size[1] +
                                      g.size[2] * g.size[2]);
      const double dist = std::sqrt(dx * dx + dy * dy + dz * dz);
      if (g.type != mjGEOM_PLANE && dist - radius > cull) continue;
      // Entirely outside the view cone.
      if (g.type != mjGEOM_PLANE && dist > radius) {
        const double cos_angle = (dx * fwd[0] + dy * fwd[1] + dz * fwd[2]) / dist;
        const double limit = half_cone + std::asin(radius / dist);
        if (limit < M_PI && cos_angle < std::cos(limit)) continue;
      }
    }
    scene_.geoms[n] = g;
    scene_.geoms[n].segid = n;
    ++n;
  }
  scene_.ngeom = n;
  scene_.flags[mjRND_SHADOW] = options_.shadows;
  scene_.flags[mjRND_REFLECTION] = options_.reflections;
  // Segmentation colours come from ids alone: skip the sky and the fog.
  const bool ids = scene_.flags[mjRND_SEGMENT];
  scene_.flags[mjRND_SKYBOX] = options_.skybox && !ids;
  scene_.flags[mjRND_FOG] = options_.fog && !ids;
  mjrRect viewport = {0, 0, width, height};
  mjr_render(viewport, &scene_, &context_);
  return absl::OkStatus();
}

absl::Status OffscreenRenderer::Render(mjData* d, int camera_id, int width, int height,
                                       uint8_t* rgb, float* depth) {
  scene_.flags[mjRND_SEGMENT] = 0;
  scene_.flags[mjRND_IDCOLOR] = 0;
  const absl::Status drawn = Draw(d, camera_id, width, height);
  if (!drawn.ok()) return drawn;
  mjrRect viewport = {0, 0, width, height};
  mjr_readPixels(rgb != nullptr ? rgb_scratch_.data() : nullptr,
                 depth != nullptr ? depth_scratch_.data() : nullptr, viewport, &context_);
  // OpenGL's origin is the bottom-left corner: flip rows.
  const size_t row = static_cast<size_t>(width) * 3;
  for (int y = 0; y < height && rgb != nullptr; ++y) {
    std::memcpy(rgb + y * row, rgb_scratch_.data() + (height - 1 - y) * row, row);
  }
  if (depth != nullptr) {
    const double extent = model_->stat.extent;
    const double znear = model_->vis.map.znear * extent, zfar = model_->vis.map.zfar * extent;
    for (int y = 0; y < height; ++y) {
      const float* src = depth_scratch_.data() + static_cast<size_t>(height - 1 - y) * width;
      for (int x = 0; x < width; ++x) {
        depth[y * width + x] =
            static_cast<float>(znear / (1.0 - src[x] * (1.0 - znear / zfar)));
      }
    }
  }
  return absl::OkStatus();
}

absl::Status OffscreenRenderer::RenderGeomIds(mjData* d, int camera_id, int width, int height,
                                              int32_t* geom_ids) {
  scene_.flags[mjRND_SEGMENT] = 1;
  scene_.flags[mjRND_IDCOLOR] = 1;
  const absl::Status drawn = Draw(d, camera_id, width, height);
  scene_.flags[mjRND_SEGMENT] = 0;
  scene_.flags[mjRND_IDCOLOR] = 0;
  if (!drawn.ok()) return drawn;
  mjrRect viewport = {0, 0, width, height};
  mjr_readPixels(rgb_scratch_.data(), nullptr, viewport, &context_);
  for (int y = 0; y < height; ++y) {
    const uint8_t* src = rgb_scratch_.data() + static_cast<size_t>(height - 1 - y) * width * 3;
    for (int x = 0; x < width; ++x) {
      // Colour = segid + 1, little-endian in R, G, B; 0 is the background.
      const int code = src[3 * x] | (src[3 * x + 1] << 8) | (src[3 * x + 2] << 16);
      int32_t id = -1;
      if (code > 0 && code <= scene_.ngeom) {
        const mjvGeom& g = scene_.geoms[code - 1];
        if (g.objtype == mjOBJ_GEOM) id = g.objid;
      }
      geom_ids[y * width + x] = id;
    }
  }
  return absl::OkStatus();
}

}  // namespace carnet::envs
