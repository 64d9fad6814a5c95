// The per-step input of the frozen backbones in the driving task, built as
// for imitation (SPEC 2.1): T front-camera frames spaced `delta` control
// steps apart and ending at the current step t (steps t-(T-1)delta, ..., t;
// 5 frames, delta 4 by default), with the sensor vector and the action taken
// at each of those steps. Steps before the episode's first one repeat it
// (its frame and sensors, and "no action" = -1), so a window exists from
// step 0. Only the last (T-1)*delta + 1 steps are kept: memory does not
// grow with the episode.
#ifndef CARNET_RL_FRAME_WINDOW_H_
#define CARNET_RL_FRAME_WINDOW_H_

#include <cstdint>
#include <vector>

namespace carnet::rl {

struct FrameWindowConfig {
  int frames = 5;  // SPEC 2.1 window length T
  int delta = 4;   // SPEC 2.1 spacing, in control steps
};

class FrameWindow {
 public:
  // frame_bytes: height*width of one grayscale frame; sensor_dim: floats
  // per step.
  FrameWindow(const FrameWindowConfig& config, int64_t frame_bytes, int sensor_dim);

  // Starts an episode with its first observation (step 0).
  void Reset(const uint8_t* frame, const std::vector<float>& sensors);
  // Records the action chosen at the current step, then the next step's
  // observation.
  void Push(int action, const uint8_t* frame, const std::vector<float>& sensors);

  int64_t step() const { return step_; }
  // The episode steps the window covers, oldest first, clamped at 0.
  std::vector<int64_t> WindowSteps() const;
  // frames: T*frame_bytes (oldest first); sensors: T*sensor_dim; actions:
  // the T-1 actions taken at the window's first T-1 steps (-1 where the
  // step lies before the episode) - the conditioning c_t of World Models.
  void Frames(uint8_t* out) const;
  std::vector<float> Sensors() const;
  std::vector<int> Actions() const;

  int frames() const { return config_.frames; }
  // Steps kept, (T-1)*delta + 1: step s sits in slot s % span().
  int64_t span() const { return span_; }
  int64_t frame_bytes() const { return frame_bytes_; }
  int sensor_dim() const { return sensor_dim_; }

 private:
  int64_t Slot(int64_t step) const { return step % span_; }

  FrameWindowConfig config_;
  int64_t frame_bytes_;
  int sensor_dim_;
  int64_t span_;                        // (T-1)*delta + 1 steps kept
  std::vector<uint8_t> frames_;         // span_ * frame_bytes_
  std::vector<float> sensors_;          // span_ * sensor_dim_
  std::vector<int> actions_;            // span_: action taken at that step (-1 until chosen)
  int64_t step_ = -1;
};

}  // namespace carnet::rl

#endif  // CARNET_RL_FRAME_WINDOW_H_
