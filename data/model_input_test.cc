#include "data/model_input.h"

#include <ATen/ATen.h>

#include <cstdint>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace carnet::data {
namespace {

TEST(ModelInputTest, SensorsAreRawButSpeedTimesTheFloatInverseOfTheScale) {
  const float raw[4] = {0.5f, -0.2f, 0.375f, 11.5f};
  float out[4];
  ModelSensorRow(raw, out);
  EXPECT_EQ(out[0], 0.5f);
  EXPECT_EQ(out[1], -0.2f);
  EXPECT_EQ(out[2], 0.375f);
  EXPECT_EQ(out[3], 11.5f * static_cast<float>(1.0 / 23.0));
  EXPECT_NEAR(out[3], 0.5, 1e-7);
}

TEST(ModelInputTest, TheTensorFormIsTheRowFormOnEveryStep) {
  // Speeds where float32(x / 23) and x * float32(1 / 23) differ too: the
  // batch form must be the row form bitwise, not merely close.
  at::Tensor raw = at::rand({3, 5, 4}, at::kFloat) * 12.0;
  const at::Tensor got = ModelSensors(raw);
  ASSERT_EQ(got.sizes(), raw.sizes());
  const float* r = raw.contiguous().data_ptr<float>();
  const float* g = got.data_ptr<float>();
  for (int64_t i = 0; i < raw.numel(); i += 4) {
    float row[4];
    ModelSensorRow(r + i, row);
    for (int k = 0; k < 4; ++k) EXPECT_EQ(g[i + k], row[k]) << i << " " << k;
  }
  // What training computed before this function existed: a float tensor
  // times a float scale.
  at::Tensor scale = at::ones({4}, at::kFloat);
  scale[3] = 1.0 / kSpeedScale;
  EXPECT_TRUE(at::equal(got, raw * scale));
}

TEST(ModelInputTest, FramesAreCopiedOrAreaResizedThenScaled) {
  std::vector<uint8_t> src(8 * 8);
  for (size_t i = 0; i < src.size(); ++i) src[i] = static_cast<uint8_t>(i * 37 % 256);
  std::vector<uint8_t> same(64), small(16);
  ResizeGray(src.data(), 8, 8, same.data(), 8, 8);
  EXPECT_EQ(same, src);
  ResizeGray(src.data(), 8, 8, small.data(), 4, 4);
  cv::Mat expected;
  cv::resize(cv::Mat(8, 8, CV_8UC1, src.data()), expected, cv::Size(4, 4), 0, 0, cv::INTER_AREA);
  EXPECT_EQ(small, std::vector<uint8_t>(expected.data, expected.data + 16));
  std::vector<float> unit(src.size());
  GrayToUnit(src.data(), static_cast<int64_t>(src.size()), unit.data());
  for (size_t i = 0; i < src.size(); ++i) EXPECT_EQ(unit[i], static_cast<float>(src[i]) / 255.0f);
}

}  // namespace
}  // namespace carnet::data
