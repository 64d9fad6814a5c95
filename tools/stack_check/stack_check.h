// An end-to-end check of the native stack: MuJoCo renders a small scene
// offscreen (OSMesa), LibTorch filters the grayscale frame with a Sobel
// convolution, OpenCV encodes both side by side as a PNG.
#ifndef CARNET_TOOLS_STACK_CHECK_STACK_CHECK_H_
#define CARNET_TOOLS_STACK_CHECK_STACK_CHECK_H_

#include <string>

#include "absl/status/statusor.h"

namespace carnet {

struct StackCheckResult {
  int width = 0;
  int height = 0;
  double render_mean = 0;    // mean gray level of the rendered frame, [0,255]
  double render_stddev = 0;  // > 0: the frame is not constant
  double edge_mean = 0;      // mean Sobel magnitude from the torch convolution
  int mujoco_version = 0;  // mj_version(), e.g. 222 for 2.2.2
  std::string png_path;
};

// Renders, filters and writes `png_path` (atomically).
absl::StatusOr<StackCheckResult> RunStackCheck(const std::string& png_path, int size);

}  // namespace carnet

#endif  // CARNET_TOOLS_STACK_CHECK_STACK_CHECK_H_
