#include "data/model_input.h"

#include <ATen/ATen.h>

#include <cstring>

#include <opencv2/imgproc.hpp>

namespace carnet::data {
namespace {

// Looked up rather than divided (the loader converts every pixel it serves).
const std::array<float, 256> kByteToUnit = [] {
  std::array<float, 256> t{};
  for (int v = 0; v < 256; ++v) t[v] = static_cast<float>(v) / 255.0f;
  return t;
}();

// float32 multiply by float32(1 / 23): what training has always applied
// (a float tensor times a float scale), bitwise.
const float kInverseSpeedScale = static_cast<float>(1.0 / kSpeedScale);

}  // namespace

void ResizeGray(const uint8_t* src, int width, int height, uint8_t* dst, int out_width, int out_height) {
  if (width == out_width && height == out_height) {
    std::memcpy(dst, src, static_cast<size_t>(width) * height);
    return;
  }
  const cv::Mat in(height, width, CV_8UC1, const_cast<uint8_t*>(src));
  cv::Mat out(out_height, out_width, CV_8UC1, dst);
  cv::resize(in, out, out.size(), 0, 0, cv::INTER_AREA);  // writes into dst
}

void GrayToUnit(const uint8_t* src, int64_t n, float* dst) {
  for (int64_t i = 0; i < n; ++i) dst[i] = kByteToUnit[src[i]];
}

void ModelSensorRow(const float* raw, float* out) {
  out[0] = raw[0];
  out[1] = raw[1];
  out[2] = raw[2];
  out[3] = raw[3] * kInverseSpeedScale;
}

at::Tensor ModelSensors(const at::Tensor& raw_sensors) {
  TORCH_CHECK(raw_sensors.size(-1) == kNumModelSensors, "ModelSensors: expected ", kNumModelSensors,
              " sensors per step, got ", raw_sensors.size(-1));
  at::Tensor out = raw_sensors.to(at::kCPU, at::kFloat).contiguous().clone();
  float* p = out.data_ptr<float>();
  for (int64_t i = 0; i < out.numel(); i += kNumModelSensors) ModelSensorRow(p + i, p + i);
  return out.to(raw_sensors.device());
}

}  // namespace carnet::data
