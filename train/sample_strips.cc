#include "train/sample_strips.h"

#include <torch/torch.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "absl/strings/str_cat.h"
#include "core/atomic_file.h"
#include "core/status_macros.h"

namespace carnet::train {

absl::Status WriteStrip(const std::string& path, const std::vector<at::Tensor>& rows) {
  if (rows.empty()) return absl::InvalidArgumentError(absl::StrCat(path, ": a strip needs at least one row"));
  const int64_t h = rows[0].size(2), w = rows[0].size(3);
  int64_t columns = 0;
  for (const at::Tensor& row : rows) {
    if (row.dim() != 4 || row.size(1) != 1 || row.size(2) != h || row.size(3) != w) {
      return absl::InvalidArgumentError(absl::StrCat(path, ": strip rows must be (N, 1, ", h, ", ", w, "), got ",
                                                     c10::str(row.sizes())));
    }
    columns = std::max(columns, row.size(0));
  }
  constexpr int kGap = 2;  // white lines between frames
  cv::Mat strip(static_cast<int>(rows.size() * (h + kGap) - kGap), static_cast<int>(columns * (w + kGap) - kGap),
                CV_8UC1, cv::Scalar(255));
  for (size_t r = 0; r < rows.size(); ++r) {
    const at::Tensor bytes =
        (rows[r].detach().to(torch::kCPU).to(torch::kFloat).clamp(0, 1) * 255).round().to(torch::kUInt8).contiguous();
    for (int64_t c = 0; c < bytes.size(0); ++c) {
      cv::Mat frame(static_cast<int>(h), static_cast<int>(w), CV_8UC1, bytes[c].data_ptr<uint8_t>());
      frame.copyTo(strip(cv::Rect(static_cast<int>(c * (w + kGap)), static_cast<int>(r * (h + kGap)),
                                  static_cast<int>(w), static_cast<int>(h))));
    }
  }
  std::vector<uint8_t> png;
  if (!cv::imencode(".png", strip, png)) return absl::InternalError(absl::StrCat(path, ": PNG encoding failed"));
  const size_t slash = path.rfind('/');
  if (slash != std::string::npos) RETURN_IF_ERROR(MakeDirs(path.substr(0, slash)));
  return WriteFileAtomically(path, std::string(png.begin(), png.end()));
}

}  // namespace carnet::train
