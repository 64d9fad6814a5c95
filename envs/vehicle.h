// The ego car in MuJoCo: a chassis on a free joint, two steered front
// wheels (Ackermann geometry, position servos) and four spinning wheels
// with drive torque on the rear axle and brake torque on all four; sphere
// wheels on the ground plane keep the contact cheap and stable. Controls are
// CARLA's: throttle [0,1], steer [-1,1] (positive turns right), brake [0,1].
#ifndef CARNET_ENVS_VEHICLE_H_
#define CARNET_ENVS_VEHICLE_H_

#include <string>
#include <vector>

#include <mujoco/mujoco.h>

#include "absl/status/statusor.h"

namespace carnet::envs {

struct Controls {
  double throttle = 0, steer = 0, brake = 0;
  bool operator==(const Controls& o) const {
    return throttle == o.throttle && steer == o.steer && brake == o.brake;
  }
};

// Clamps each control to its range.
Controls ClampControls(const Controls& c);

// SPEC 4: acc = [-3,0,3][a/3], steer = [-0.2,0,0.2][a%3]; acc > 0 ->
// throttle = clip(acc/3), else brake = clip(-acc/8). The actions are the
// action classes of data/action_classes.h (data::kNumActionClasses of them):
// controls -> class inverts action -> controls.
Controls ActionToControls(int action);

struct VehicleParams {
  double mass = 1200;          // kg (chassis + wheels)
  double wheelbase = 2.7;      // m
  double track = 1.6;          // m
  double wheel_radius = 0.35;  // m
  double max_steer = 0.6;      // rad of the road wheels at |steer| = 1
  double drive_accel = 4.0;    // m/s^2 at full throttle from rest
  double brake_decel = 8.0;    // m/s^2 at full brake
  double top_speed = 30.0;     // m/s where the drive torque reaches zero
};

// MJCF: the ego <body> (cameras "cam_front/left/right/rear", IMU site), its
// <actuator> and <sensor> children. Vehicle geoms are named "veh_ego_...".
std::string EgoBodyXml(const VehicleParams& p, const std::string& material);
// The geoms that touch the world, for its contact pairs: the chassis (what a
// collision is) and the four wheels (on the ground). No ego geom collides by
// type or affinity.
inline constexpr const char* kEgoChassisGeom = "veh_ego_chassis";
std::vector<std::string> EgoWheelGeomNames();
std::string EgoActuatorXml(const VehicleParams& p);
std::string EgoSensorXml();

// Binds to a compiled model and turns controls into actuator commands.
class EgoVehicle {
 public:
  static absl::StatusOr<EgoVehicle> Bind(const mjModel* m, const VehicleParams& p);
  // Sets d->ctrl for `c`; call before every physics substep.
  void Apply(const mjModel* m, mjData* d, const Controls& c) const;
  // Places the car at rest at (x, y) with heading yaw.
  void Place(const mjModel* m, mjData* d, double x, double y, double yaw) const;
  double x(const mjData* d) const { return d->xpos[3 * body_]; }
  double y(const mjData* d) const { return d->xpos[3 * body_ + 1]; }
  double yaw(const mjData* d) const;
  // Signed forward speed and lateral velocity (m/s) in the car frame.
  double forward_speed(const mjData* d) const;
  double lateral_speed(const mjData* d) const;
  const double* accel(const mjData* d) const { return d->sensordata + accel_adr_; }
  const double* gyro(const mjData* d) const { return d->sensordata + gyro_adr_; }
  int body() const { return body_; }
  int chassis_geom() const { return chassis_geom_; }
  const VehicleParams& params() const { return p_; }

 private:
  VehicleParams p_;
  int body_ = -1, chassis_geom_ = -1, qpos_adr_ = -1, qvel_adr_ = -1;
  int steer_act_[2] = {-1, -1};     // left, right
  int torque_act_[4] = {-1, -1, -1, -1};  // fl, fr, rl, rr
  int spin_dof_[4] = {-1, -1, -1, -1};
  int accel_adr_ = 0, gyro_adr_ = 0, vel_adr_ = 0;
};

}  // namespace carnet::envs

#endif  // CARNET_ENVS_VEHICLE_H_
