#include "rl/frame_window.h"

#include <algorithm>
#include <cstring>

namespace carnet::rl {

FrameWindow::FrameWindow(const FrameWindowConfig& config, int64_t frame_bytes, int sensor_dim)
    : config_(config),
      frame_bytes_(frame_bytes),
      sensor_dim_(sensor_dim),
      span_(static_cast<int64_t>(std::max(config.frames, 1) - 1) * std::max(config.delta, 1) + 1),
      frames_(span_ * frame_bytes, 0),
      sensors_(span_ * sensor_dim, 0.f),
      actions_(span_, -1) {}

void FrameWindow::Reset(const uint8_t* frame, const std::vector<float>& sensors) {
  step_ = 0;
  std::fill(actions_.begin(), actions_.end(), -1);
  std::memcpy(&frames_[0], frame, frame_bytes_);
  std::copy_n(sensors.begin(), std::min<size_t>(sensors.size(), sensor_dim_), sensors_.begin());
}

void FrameWindow::Push(int action, const uint8_t* frame, const std::vector<float>& sensors) {
  actions_[Slot(step_)] = action;
  ++step_;
  const int64_t slot = Slot(step_);
  actions_[slot] = -1;
  std::memcpy(&frames_[slot * frame_bytes_], frame, frame_bytes_);
  std::copy_n(sensors.begin(), std::min<size_t>(sensors.size(), sensor_dim_), sensors_.begin() + slot * sensor_dim_);
}

std::vector<int64_t> FrameWindow::WindowSteps() const {
  std::vector<int64_t> steps(config_.frames);
  for (int i = 0; i < config_.frames; ++i) {
    steps[i] = std::max<int64_t>(0, step_ - static_cast<int64_t>(config_.frames - 1 - i) * config_.delta);
  }
  return steps;
}

void FrameWindow::Frames(uint8_t* out) const {
  const std::vector<int64_t> steps = WindowSteps();
  for (int i = 0; i < config_.frames; ++i) {
    std::memcpy(out + i * frame_bytes_, &frames_[Slot(steps[i]) * frame_bytes_], frame_bytes_);
  }
}

std::vector<float> FrameWindow::Sensors() const {
  std::vector<float> out(config_.frames * sensor_dim_);
  const std::vector<int64_t> steps = WindowSteps();
  for (int i = 0; i < config_.frames; ++i) {
    std::copy_n(sensors_.begin() + Slot(steps[i]) * sensor_dim_, sensor_dim_, out.begin() + i * sensor_dim_);
  }
  return out;
}

std::vector<int> FrameWindow::Actions() const {
  std::vector<int> out(config_.frames - 1);
  for (int i = 0; i + 1 < config_.frames; ++i) {
    // A step clamped to 0 that the window reaches only by padding lies
    // before the episode: no action was taken there.
    const int64_t unclamped = step_ - static_cast<int64_t>(config_.frames - 1 - i) * config_.delta;
    out[i] = unclamped < 0 ? -1 : actions_[Slot(unclamped)];
  }
  return out;
}

}  // namespace carnet::rl
