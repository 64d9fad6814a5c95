#include "tools/stack_check/stack_check.h"

#include <mujoco/mujoco.h>
#include <torch/types.h>
#include <torch/utils.h>

#include <cstring>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/atomic_file.h"
#include "core/status_macros.h"
#include "envs/offscreen_renderer.h"

namespace carnet {
namespace {

// A ground plane, a road strip and a few boxes seen from a car-height camera.
constexpr char kSceneXml[] = R"(
<mujoco>
  <visual><global offwidth="512" offheight="512"/></visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1=".35 .35 .35" rgb2=".45 .45 .45" width="64" height="64"/>
    <material name="grid" texture="grid" texrepeat="20 20"/>
  </asset>
  <worldbody>
    <light pos="0 0 20" dir="0 0 -1" directional="true"/>
    <geom type="plane" size="50 50 0.1" material="grid"/>
    <geom type="box" size="40 2 0.01" pos="10 0 0.01" rgba=".15 .15 .15 1"/>
    <geom type="box" size="40 0.08 0.011" pos="10 0 0.011" rgba=".9 .9 .9 1"/>
    <geom type="box" size="2 2 3" pos="12 6 3" rgba=".7 .3 .2 1"/>
    <geom type="box" size="2 2 5" pos="20 -7 5" rgba=".3 .4 .7 1"/>
    <body pos="8 0.9 0.8"><freejoint/><geom type="box" size="1.2 0.6 0.5" rgba=".8 .8 .1 1"/></body>
    <camera name="front" pos="0 0 1.6" xyaxes="0 -1 0 0.1 0 1"/>
  </worldbody>
</mujoco>
)";

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};

}  // namespace

absl::StatusOr<StackCheckResult> RunStackCheck(const std::string& png_path, int size) {
  // MuJoCo: load from memory through a virtual file system.
  mjVFS vfs;
  mj_defaultVFS(&vfs);
  mj_makeEmptyFileVFS(&vfs, "scene.xml", sizeof(kSceneXml));
  std::memcpy(vfs.filedata[vfs.nfile - 1], kSceneXml, sizeof(kSceneXml));
  char error[1000] = "";
  std::unique_ptr<mjModel, ModelDeleter> model(mj_loadXML("scene.xml", &vfs, error, sizeof(error)));
  mj_deleteVFS(&vfs);
  if (!model) return absl::InternalError(absl::StrCat("mujoco: cannot load the scene: ", error));
  std::unique_ptr<mjData, DataDeleter> data(mj_makeData(model.get()));
  for (int i = 0; i < 50; ++i) mj_step(model.get(), data.get());  // the box settles under gravity

  envs::RenderOptions options;
  options.width = options.height = size;
  ASSIGN_OR_RETURN(auto renderer, envs::OffscreenRenderer::Create(model.get(), options));
  renderer->UpdateScene(data.get());
  std::vector<uint8_t> rgb(static_cast<size_t>(size) * size * 3);
  RETURN_IF_ERROR(renderer->Render(data.get(), mj_name2id(model.get(), mjOBJ_CAMERA, "front"), size,
                                   size, rgb.data(), nullptr));

  // OpenCV: RGB -> grayscale.
  cv::Mat rgb_mat(size, size, CV_8UC3, rgb.data());
  cv::Mat gray;
  cv::cvtColor(rgb_mat, gray, cv::COLOR_RGB2GRAY);

  // LibTorch: Sobel magnitude as a 2-channel convolution.
  torch::NoGradGuard no_grad;
  torch::Tensor x = torch::from_blob(gray.data, {1, 1, size, size}, torch::kUInt8).to(torch::kFloat32) / 255.0;
  torch::Tensor kernels = torch::tensor({-1.f, 0.f, 1.f, -2.f, 0.f, 2.f, -1.f, 0.f, 1.f}).view({1, 1, 3, 3});
  kernels = torch::cat({kernels, kernels.transpose(2, 3)}, 0);
  torch::Tensor g = torch::conv2d(x, kernels, {}, 1, 1);
  torch::Tensor edges = (g.pow(2).sum(1, true)).sqrt().clamp_max(1.0);
  torch::Tensor edges_u8 = (edges * 255).to(torch::kUInt8).contiguous();
  cv::Mat edge_mat(size, size, CV_8UC1, edges_u8.data_ptr<uint8_t>());

  cv::Mat bgr, edge_bgr, strip;
  cv::cvtColor(rgb_mat, bgr, cv::COLOR_RGB2BGR);
  cv::cvtColor(edge_mat, edge_bgr, cv::COLOR_GRAY2BGR);
  cv::hconcat(bgr, edge_bgr, strip);
  std::vector<uchar> png;
  if (!cv::imencode(".png", strip, png)) return absl::InternalError("opencv: cannot encode the PNG");
  RETURN_IF_ERROR(WriteFileAtomically(png_path, std::string_view(reinterpret_cast<char*>(png.data()), png.size())));

  cv::Scalar mean, stddev;
  cv::meanStdDev(gray, mean, stddev);
  StackCheckResult result;
  result.width = result.height = size;
  result.render_mean = mean[0];
  result.render_stddev = stddev[0];
  result.edge_mean = edges.mean().item<double>();
  result.mujoco_version = mj_version();
  result.png_path = png_path;
  return result;
}

}  // namespace carnet
