// The one image-strip writer: rows of images side by side on a white
// canvas, one PNG, written atomically. What a run's samples/ (train/), a DQN
// run's evaluation episode (rl/), the dream tool (baselines/) and the
// reports' figure strips (reports/) draw, each with its own StripStyle.
#ifndef CARNET_CORE_IMAGE_STRIP_H_
#define CARNET_CORE_IMAGE_STRIP_H_

#include <string>
#include <utility>
#include <vector>

#include <ATen/core/Tensor.h>
#include <opencv2/core.hpp>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace carnet {

struct StripRow {
  StripRow(std::string label = "", std::vector<cv::Mat> images = {}, std::vector<std::string> captions = {})
      : label(std::move(label)), images(std::move(images)), captions(std::move(captions)) {}
  std::string label;            // drawn in the label column (StripStyle::label_width)
  std::vector<cv::Mat> images;  // 8-bit, 1 or 3 channels
  std::vector<std::string> captions;  // empty, or one per image: drawn on its tile's top left
};

struct StripStyle {
  int tile = 0;         // every tile scaled (nearest) to this height; 0: images as they are
  int gap = 2;          // white pixels between tiles and between rows
  int label_width = 0;  // width of the row-label column at the left; 0: none
  bool border = false;  // a gap above the first row, below the last and right of the last column too
  bool color = false;   // a BGR canvas (captions and labels need one), else 8-bit gray
};

// Labelled rows, tiles scaled to `tile` pixels high, 4-pixel gaps and a
// border, colour: the reports' figure strips and the dream tool.
inline StripStyle LabelledStripStyle(int tile = 96) { return StripStyle{tile, 4, 150, true, true}; }

// The canvas: columns as wide as the widest (scaled) image, rows `tile` (or
// the tallest image) high. InvalidArgument for no images, an image that is
// not 8-bit with 1 or 3 channels, or a colour image on a gray canvas.
absl::StatusOr<cv::Mat> ComposeStrip(const std::vector<StripRow>& rows, const StripStyle& style);

// ComposeStrip, then WritePng.
absl::Status WriteStrip(const std::vector<StripRow>& rows, const std::string& png, const StripStyle& style);

// An image as PNG, atomically, creating the parent directory.
absl::Status WritePng(const cv::Mat& image, const std::string& png);

// (N, 1, H, W) in [0, 1] -> N 8-bit gray images (clamped, rounded).
std::vector<cv::Mat> ToGrayImages(const at::Tensor& frames);

// A run's sample strip (its samples/ folder): each tensor (N, 1, H, W) in
// [0, 1] one row, rows of the same H and W, 2 white pixels between frames,
// gray. InvalidArgument naming `png` otherwise.
absl::Status WriteFrameStrip(const std::string& png, const std::vector<at::Tensor>& rows);

}  // namespace carnet

#endif  // CARNET_CORE_IMAGE_STRIP_H_
