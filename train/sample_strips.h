// Image strips for a run's samples/ folder: rows of frames side by side
// (e.g. test frames over their reconstructions), one 8-bit grayscale PNG,
// written atomically.
#ifndef CARNET_TRAIN_SAMPLE_STRIPS_H_
#define CARNET_TRAIN_SAMPLE_STRIPS_H_

#include <string>
#include <vector>

#include <ATen/core/Tensor.h>

#include "absl/status/status.h"

namespace carnet::train {

// Each row is (N, 1, H, W) in [0, 1] (clamped); rows may differ in N but not
// in H and W. Creates the parent directory of `path`.
absl::Status WriteStrip(const std::string& path, const std::vector<at::Tensor>& rows);

}  // namespace carnet::train

#endif  // CARNET_TRAIN_SAMPLE_STRIPS_H_
