// One step as every model takes it (SPEC 1.3 b, 2.1), defined once for
// training (data::Loader's frames, then ModelSensors on the batch's raw
// sensors) and for acting (rl/observation_pipeline), so the two cannot
// drift apart: rl/observation_pipeline_test feeds the same recorded steps
// through both and compares the inputs bitwise.
//   frame    the gray frame resized to the model's input with OpenCV
//            INTER_AREA on uint8 (a copy when the sizes agree), then v / 255.0f
//   sensors  throttle, steer, brake as recorded, speed * float32(1 / kSpeedScale)
#ifndef CARNET_DATA_MODEL_INPUT_H_
#define CARNET_DATA_MODEL_INPUT_H_

#include <array>
#include <cstdint>

#include <ATen/core/Tensor.h>

namespace carnet::data {

// The sensors a model reads, in the order it reads them.
inline constexpr int kNumModelSensors = 4;
inline constexpr std::array<const char*, kNumModelSensors> kModelSensorNames = {"throttle", "steer", "brake",
                                                                                "speed"};
// Speed enters the sensor vector divided by this (SPEC 1.3 b).
inline constexpr double kSpeedScale = 23.0;

// `src` (width x height) into `dst` (out_width x out_height).
void ResizeGray(const uint8_t* src, int width, int height, uint8_t* dst, int out_width, int out_height);

// v / 255.0f for each of the `n` bytes (what the reference's x.float() / 255 gives).
void GrayToUnit(const uint8_t* src, int64_t n, float* dst);

// The model's sensor vector of one step's raw throttle, steer, brake, speed
// (`out` may be `raw`).
void ModelSensorRow(const float* raw, float* out);

// ModelSensorRow over every step of raw sensors (..., 4) float32, on the
// tensor's device. It is also the target of the sensor prediction.
at::Tensor ModelSensors(const at::Tensor& raw_sensors);

}  // namespace carnet::data

#endif  // CARNET_DATA_MODEL_INPUT_H_
