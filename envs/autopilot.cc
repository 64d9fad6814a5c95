#include "envs/autopilot.h"

#include <algorithm>
#include <cmath>

namespace carnet::envs {

void Autopilot::Reset() {
  integral_ = prev_error_ = steer_ = target_ = 0;
}

Controls Autopilot::Step(const AutopilotInput& in) {
  const Path& path = *in.path;
  // Steering: pure pursuit from the rear axle.
  const double v = std::max(0.0, in.speed);
  const double lookahead = std::clamp(p_.min_lookahead + p_.lookahead_per_speed * v, p_.min_lookahead, p_.max_lookahead);
  const Vec2 fwd{std::cos(in.yaw), std::sin(in.yaw)};
  const Vec2 rear = in.pos - fwd * (wheelbase_ / 2);
  const Vec2 target = path.PointAt(in.pose.s + lookahead);
  const Vec2 rel = target - rear;
  const double alpha = WrapAngle(std::atan2(rel.y, rel.x) - in.yaw);
  const double dist = std::max(1.0, rel.Norm());
  const double wheel = std::atan(2 * wheelbase_ * std::sin(alpha) / dist);
  // CARLA convention: positive steer turns right (wheel angle negative).
  const double want_steer = std::clamp(-wheel / max_steer_, -1.0, 1.0);
  steer_ += std::clamp(want_steer - steer_, -p_.steer_rate, p_.steer_rate);

  // Target speed: the slowest of cruise, curvature ahead, stop points.
  double target_speed = p_.cruise_speed;
  for (double ds = 0; ds <= 15; ds += 2.5) {
    const double h0 = path.HeadingAt(in.pose.s + ds), h1 = path.HeadingAt(in.pose.s + ds + 2.5);
    const double curvature = std::abs(WrapAngle(h1 - h0)) / 2.5;
    if (curvature > 1e-3) target_speed = std::min(target_speed, std::sqrt(p_.max_lateral_accel / curvature));
  }
  auto stop_within = [&](double d) { return std::sqrt(2 * p_.comfort_decel * std::max(0.0, d)); };
  target_speed = std::min(target_speed, stop_within(in.stop_distance - p_.stop_margin));
  target_speed = std::min(target_speed, stop_within(in.gap_ahead - p_.lead_gap));
  target_speed = std::min(target_speed, stop_within(path.length() - in.pose.s - 2.0));
  target_ = target_speed;

  // Speed PID.
  Controls c;
  c.steer = steer_;
  const double error = target_speed - v;
  integral_ = std::clamp(integral_ + error * p_.dt, -3.0, 3.0);
  const double u = p_.kp * error + p_.ki * integral_ + p_.kd * (error - prev_error_) / p_.dt;
  prev_error_ = error;
  if (target_speed < 0.05 && v < 0.5) {
    integral_ = 0;
    c.brake = 1.0;  // hold at a standstill
  } else if (u >= 0) {
    c.throttle = std::min(u, p_.max_throttle);
  } else {
    c.brake = std::min(-u * 0.5, 1.0);
  }
  return c;
}

}  // namespace carnet::envs
