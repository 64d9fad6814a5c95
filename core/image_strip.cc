#include "core/image_strip.h"

#include <torch/types.h>

#include <algorithm>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "core/atomic_file.h"
#include "core/status_macros.h"

namespace carnet {
namespace {

constexpr double kLabelScale = 0.45;
constexpr int kLineHeight = 16;

// `label` cut at spaces into lines at most `width` pixels wide (a longer
// word keeps a line of its own), so long variant names stay readable.
std::vector<std::string> WrapLabel(const std::string& label, int width) {
  std::vector<std::string> lines;
  std::string line;
  for (absl::string_view word : absl::StrSplit(label, ' ', absl::SkipEmpty())) {
    const std::string candidate = line.empty() ? std::string(word) : absl::StrCat(line, " ", word);
    int baseline = 0;
    if (!line.empty() &&
        cv::getTextSize(candidate, cv::FONT_HERSHEY_SIMPLEX, kLabelScale, 1, &baseline).width > width) {
      lines.push_back(line);
      line = std::string(word);
    } else {
      line = candidate;
    }
  }
  if (!line.empty()) lines.push_back(line);
  return lines;
}

// Scaled to `height` keeping the aspect ratio (rounded up).
int ScaledWidth(const cv::Mat& m, int height) { return (m.cols * height + m.rows - 1) / m.rows; }

}  // namespace

absl::StatusOr<cv::Mat> ComposeStrip(const std::vector<StripRow>& rows, const StripStyle& style) {
  size_t columns = 0;
  for (const StripRow& r : rows) columns = std::max(columns, r.images.size());
  if (rows.empty() || columns == 0) return absl::InvalidArgumentError("image strip: no images");
  int tile_width = 0, tile_height = style.tile;
  for (const StripRow& r : rows) {
    if (!r.captions.empty() && r.captions.size() != r.images.size()) {
      return absl::InvalidArgumentError(absl::StrCat("image strip row '", r.label, "': ", r.captions.size(),
                                                     " captions for ", r.images.size(), " images"));
    }
    for (const cv::Mat& m : r.images) {
      if (m.empty() || m.depth() != CV_8U || (m.channels() != 1 && m.channels() != 3) ||
          (m.channels() == 3 && !style.color)) {
        return absl::InvalidArgumentError(absl::StrCat("image strip row '", r.label, "': images must be 8-bit with ",
                                                       style.color ? "1 or 3 channels" : "1 channel"));
      }
      if (style.tile > 0) {
        tile_width = std::max(tile_width, ScaledWidth(m, style.tile));
      } else {
        tile_width = std::max(tile_width, m.cols);
        tile_height = std::max(tile_height, m.rows);
      }
    }
  }
  const int gap = style.gap, n = static_cast<int>(rows.size()), cols = static_cast<int>(columns);
  const int edge = style.border ? gap : -gap;  // what the outer edges add beyond the gaps between
  const int width = style.label_width + cols * (tile_width + gap) + (style.border ? 0 : -gap);
  const int height = n * (tile_height + gap) + edge;
  cv::Mat canvas(height, width, style.color ? CV_8UC3 : CV_8UC1, cv::Scalar::all(255));
  for (int r = 0; r < n; ++r) {
    const StripRow& row = rows[r];
    const int y = (style.border ? gap : 0) + r * (tile_height + gap);
    if (style.label_width > 0) {
      const std::vector<std::string> lines = WrapLabel(row.label, style.label_width - 10);
      const int first_baseline = y + tile_height / 2 + 5 - (static_cast<int>(lines.size()) - 1) * kLineHeight / 2;
      for (size_t l = 0; l < lines.size(); ++l) {
        cv::putText(canvas, lines[l], cv::Point(6, first_baseline + static_cast<int>(l) * kLineHeight),
                    cv::FONT_HERSHEY_SIMPLEX, kLabelScale, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
      }
    }
    for (size_t c = 0; c < row.images.size(); ++c) {
      cv::Mat tile = row.images[c];
      if (style.color && tile.channels() == 1) cv::cvtColor(tile, tile, cv::COLOR_GRAY2BGR);
      if (style.tile > 0) cv::resize(tile, tile, cv::Size(ScaledWidth(tile, style.tile), style.tile), 0, 0, cv::INTER_NEAREST);
      if (!row.captions.empty()) {
        tile = tile.clone();  // drawn on the tile, so a caption never spills over its neighbour
        cv::putText(tile, row.captions[c], cv::Point(2, 10), cv::FONT_HERSHEY_PLAIN, 0.7, cv::Scalar(0, 255, 255), 1);
      }
      const int x = style.label_width + static_cast<int>(c) * (tile_width + gap);
      tile.copyTo(canvas(cv::Rect(x, y, tile.cols, tile.rows)));
    }
  }
  return canvas;
}

absl::Status WritePng(const cv::Mat& image, const std::string& png) {
  std::vector<uchar> bytes;
  if (!cv::imencode(".png", image, bytes)) return absl::InternalError(absl::StrCat("PNG encoding failed: ", png));
  const size_t slash = png.rfind('/');
  if (slash != std::string::npos) RETURN_IF_ERROR(MakeDirs(png.substr(0, slash)));
  return WriteFileAtomically(png, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

absl::Status WriteStrip(const std::vector<StripRow>& rows, const std::string& png, const StripStyle& style) {
  ASSIGN_OR_RETURN(cv::Mat canvas, ComposeStrip(rows, style));
  return WritePng(canvas, png);
}

std::vector<cv::Mat> ToGrayImages(const at::Tensor& frames) {
  const at::Tensor bytes =
      (frames.detach().to(torch::kCPU, torch::kFloat).clamp(0.0, 1.0) * 255.0).round().to(torch::kUInt8).contiguous();
  std::vector<cv::Mat> images;
  for (int64_t i = 0; i < bytes.size(0); ++i) {
    const at::Tensor image = bytes[i][0].contiguous();
    images.push_back(cv::Mat(static_cast<int>(image.size(0)), static_cast<int>(image.size(1)), CV_8UC1,
                             image.data_ptr<uint8_t>())
                         .clone());
  }
  return images;
}

absl::Status WriteFrameStrip(const std::string& png, const std::vector<at::Tensor>& rows) {
  if (rows.empty()) return absl::InvalidArgumentError(absl::StrCat(png, ": a strip needs at least one row"));
  const int64_t h = rows[0].size(2), w = rows[0].size(3);
  std::vector<StripRow> strip;
  for (const at::Tensor& row : rows) {
    if (row.dim() != 4 || row.size(1) != 1 || row.size(2) != h || row.size(3) != w) {
      return absl::InvalidArgumentError(absl::StrCat(png, ": strip rows must be (N, 1, ", h, ", ", w, "), got ",
                                                     c10::str(row.sizes())));
    }
    strip.push_back(StripRow{"", ToGrayImages(row), {}});
  }
  return WriteStrip(strip, png, StripStyle{});
}

}  // namespace carnet
