// The expert driver: pure pursuit on the route's centre line for steering
// and a PID on speed, with the target speed lowered for curves, red/yellow
// lights, the car ahead and the goal. Outputs change smoothly (steer rate
// limit, PID on a ramped target) so logged controls are continuous.
#ifndef CARNET_ENVS_AUTOPILOT_H_
#define CARNET_ENVS_AUTOPILOT_H_

#include "envs/road_graph.h"
#include "envs/vehicle.h"

namespace carnet::envs {

struct AutopilotParams {
  double cruise_speed = 7.0;     // m/s (25 km/h, under the 30 km/h reward limit)
  double max_lateral_accel = 2.0;
  double comfort_decel = 3.0;    // m/s^2 for planned stops
  double stop_margin = 1.0;      // m before the stop line / lead car gap
  double lead_gap = 4.0;         // m of path kept free in front of the car's centre
  double min_lookahead = 4.0, max_lookahead = 12.0, lookahead_per_speed = 0.8;
  double kp = 0.6, ki = 0.1, kd = 0.0;
  double max_throttle = 0.8;
  double steer_rate = 0.25;      // max change per control step
  double dt = 0.1;
};

struct AutopilotInput {
  const Path* path = nullptr;
  PathPose pose;          // the car projected on the path
  Vec2 pos;               // front-axle-free reference: the car centre
  double yaw = 0, speed = 0;
  double stop_distance = 1e9;  // metres from the car centre to where it must stop
  double gap_ahead = 1e9;      // free path ahead of the car's centre (PathGap)
};

class Autopilot {
 public:
  explicit Autopilot(const AutopilotParams& p, double wheelbase, double max_steer)
      : p_(p), wheelbase_(wheelbase), max_steer_(max_steer) {}
  void Reset();
  // One control step: updates the controller state and returns the controls.
  Controls Step(const AutopilotInput& in);
  // The speed the controller aims for (for tests and logs).
  double target_speed() const { return target_; }

 private:
  AutopilotParams p_;
  double wheelbase_, max_steer_;
  double integral_ = 0, prev_error_ = 0, steer_ = 0, target_ = 0;
};

}  // namespace carnet::envs

#endif  // CARNET_ENVS_AUTOPILOT_H_
