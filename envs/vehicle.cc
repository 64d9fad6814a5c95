#include "envs/vehicle.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "data/action_classes.h"

namespace carnet::envs {

Controls ClampControls(const Controls& c) {
  return {std::clamp(c.throttle, 0.0, 1.0), std::clamp(c.steer, -1.0, 1.0), std::clamp(c.brake, 0.0, 1.0)};
}

Controls ActionToControls(int action) {
  static constexpr double kAcc[3] = {-3, 0, 3};
  static constexpr double kSteer[3] = {-0.2, 0, 0.2};
  const int a = std::clamp(action, 0, data::kNumActionClasses - 1);
  const double acc = kAcc[a / 3];
  Controls c;
  c.steer = kSteer[a % 3];
  if (acc > 0) {
    c.throttle = std::clamp(acc / 3, 0.0, 1.0);
  } else {
    c.brake = std::clamp(-acc / 8, 0.0, 1.0);
  }
  return c;
}

namespace {
constexpr const char* kWheels[4] = {"fl", "fr", "rl", "rr"};

// Camera axes for a camera looking along heading `yaw` (in the car frame),
// pitched down by `pitch`.
std::string CameraAxes(double yaw, double pitch) {
  const double fx = std::cos(yaw), fy = std::sin(yaw);
  // right = forward x up(0,0,1); image up = right x forward.
  const double rx = fy, ry = -fx;
  const double ux = std::sin(pitch) * fx, uy = std::sin(pitch) * fy, uz = std::cos(pitch);
  return absl::StrFormat("%.5f %.5f 0 %.5f %.5f %.5f", rx, ry, ux, uy, uz);
}
}  // namespace

std::string EgoBodyXml(const VehicleParams& p, const std::string& material) {
  const double r = p.wheel_radius, hx = p.wheelbase / 2, hy = p.track / 2;
  const double wheel_mass = 20, body_mass = p.mass - 4 * wheel_mass;
  std::string x = absl::StrCat("<body name=\"ego\" pos=\"0 0 ", r + 0.1, "\">\n<freejoint name=\"ego_root\"/>\n");
  absl::StrAppend(&x, "<geom name=\"", kEgoChassisGeom, "\" type=\"box\" size=\"2.25 0.9 0.3\" pos=\"0 0 0.15\" mass=\"",
                  body_mass * 0.9, "\" contype=\"0\" conaffinity=\"0\" group=\"2\" material=\"", material, "\"/>\n");
  absl::StrAppend(&x, "<geom name=\"veh_ego_cabin\" type=\"box\" size=\"1.2 0.8 0.3\" pos=\"-0.3 0 0.7\" mass=\"",
                  body_mass * 0.1, "\" contype=\"0\" conaffinity=\"0\" group=\"2\" material=\"", material, "\"/>\n");
  absl::StrAppend(&x, "<site name=\"ego_imu\" pos=\"0 0 0\"/>\n");
  // Cameras sit just outside the body so it never blocks their view.
  const double pitch = 8 * M_PI / 180;
  absl::StrAppend(&x, "<camera name=\"cam_front\" pos=\"2.35 0 1.2\" fovy=\"90\" xyaxes=\"", CameraAxes(0, pitch), "\"/>\n");
  absl::StrAppend(&x, "<camera name=\"cam_left\" pos=\"0 0.95 1.2\" fovy=\"90\" xyaxes=\"", CameraAxes(M_PI / 2, pitch), "\"/>\n");
  absl::StrAppend(&x, "<camera name=\"cam_right\" pos=\"0 -0.95 1.2\" fovy=\"90\" xyaxes=\"", CameraAxes(-M_PI / 2, pitch), "\"/>\n");
  absl::StrAppend(&x, "<camera name=\"cam_rear\" pos=\"-2.35 0 1.2\" fovy=\"90\" xyaxes=\"", CameraAxes(M_PI, pitch), "\"/>\n");
  for (int w = 0; w < 4; ++w) {
    const double wx = w < 2 ? hx : -hx, wy = (w % 2 == 0) ? hy : -hy;
    const std::string name = kWheels[w];
    const std::string wheel = absl::StrCat(
        "<body name=\"ego_wheel_", name, "\"><joint name=\"ego_spin_", name,
        "\" type=\"hinge\" axis=\"0 1 0\" armature=\"0.5\" damping=\"0.3\"/>"
        "<geom name=\"", EgoWheelGeomNames()[w], "\" type=\"sphere\" size=\"", r, "\" mass=\"", wheel_mass,
        "\" contype=\"0\" conaffinity=\"0\" condim=\"3\" friction=\"1.0 0.005 0.0001\" group=\"2\" rgba=\"0.05 0.05 0.05 1\"/></body>");
    if (w < 2) {
      absl::StrAppend(&x, "<body name=\"ego_knuckle_", name, "\" pos=\"", wx, " ", wy, " -0.1\">",
                      "<joint name=\"ego_steer_", name,
                      "\" type=\"hinge\" axis=\"0 0 1\" limited=\"true\" range=\"-0.8 0.8\" armature=\"2\" damping=\"60\"/>",
                      "<geom type=\"sphere\" size=\"0.05\" mass=\"5\" contype=\"0\" conaffinity=\"0\" group=\"3\"/>",
                      wheel, "</body>\n");
    } else {
      absl::StrAppend(&x, "<body name=\"ego_axle_", name, "\" pos=\"", wx, " ", wy, " -0.1\">", wheel, "</body>\n");
    }
  }
  absl::StrAppend(&x, "</body>\n");
  return x;
}

std::vector<std::string> EgoWheelGeomNames() {
  std::vector<std::string> names;
  for (const char* w : kWheels) names.push_back(absl::StrCat("veh_ego_wheel_", w));
  return names;
}

std::string EgoActuatorXml(const VehicleParams& p) {
  std::string x;
  for (int w = 0; w < 2; ++w) {
    absl::StrAppend(&x, "<position name=\"ego_steer_", kWheels[w], "\" joint=\"ego_steer_", kWheels[w],
                    "\" kp=\"1500\" ctrllimited=\"true\" ctrlrange=\"-0.8 0.8\"/>\n");
  }
  for (int w = 0; w < 4; ++w) {
    absl::StrAppend(&x, "<motor name=\"ego_torque_", kWheels[w], "\" joint=\"ego_spin_", kWheels[w],
                    "\" ctrllimited=\"false\"/>\n");
  }
  return x;
}

std::string EgoSensorXml() {
  return "<accelerometer name=\"ego_accel\" site=\"ego_imu\"/>\n<gyro name=\"ego_gyro\" site=\"ego_imu\"/>\n"
         "<velocimeter name=\"ego_vel\" site=\"ego_imu\"/>\n";
}

absl::StatusOr<EgoVehicle> EgoVehicle::Bind(const mjModel* m, const VehicleParams& p) {
  EgoVehicle v;
  v.p_ = p;
  auto id = [&](mjtObj type, const std::string& name, int* out) -> absl::Status {
    *out = mj_name2id(m, type, name.c_str());
    if (*out < 0) return absl::NotFoundError(absl::StrCat("EgoVehicle: model has no ", name));
    return absl::OkStatus();
  };
  absl::Status s = id(mjOBJ_BODY, "ego", &v.body_);
  if (!s.ok()) return s;
  if (!(s = id(mjOBJ_GEOM, kEgoChassisGeom, &v.chassis_geom_)).ok()) return s;
  int joint = -1;
  if (!(s = id(mjOBJ_JOINT, "ego_root", &joint)).ok()) return s;
  v.qpos_adr_ = m->jnt_qposadr[joint];
  v.qvel_adr_ = m->jnt_dofadr[joint];
  for (int w = 0; w < 4; ++w) {
    if (w < 2 && !(s = id(mjOBJ_ACTUATOR, absl::StrCat("ego_steer_", kWheels[w]), &v.steer_act_[w])).ok()) return s;
    if (!(s = id(mjOBJ_ACTUATOR, absl::StrCat("ego_torque_", kWheels[w]), &v.torque_act_[w])).ok()) return s;
    int spin = -1;
    if (!(s = id(mjOBJ_JOINT, absl::StrCat("ego_spin_", kWheels[w]), &spin)).ok()) return s;
    v.spin_dof_[w] = m->jnt_dofadr[spin];
  }
  int sensor = -1;
  if (!(s = id(mjOBJ_SENSOR, "ego_accel", &sensor)).ok()) return s;
  v.accel_adr_ = m->sensor_adr[sensor];
  if (!(s = id(mjOBJ_SENSOR, "ego_gyro", &sensor)).ok()) return s;
  v.gyro_adr_ = m->sensor_adr[sensor];
  if (!(s = id(mjOBJ_SENSOR, "ego_vel", &sensor)).ok()) return s;
  v.vel_adr_ = m->sensor_adr[sensor];
  return v;
}

void EgoVehicle::Apply(const mjModel* m, mjData* d, const Controls& raw) const {
  const Controls c = ClampControls(raw);
  // Ackermann: the inner wheel turns more. Positive steer turns right,
  // i.e. a negative rotation about z.
  const double delta = -c.steer * p_.max_steer;
  double left = delta, right = delta;
  if (std::abs(delta) > 1e-6) {
    const double turn_radius = p_.wheelbase / std::tan(std::abs(delta));
    const double inner = std::atan(p_.wheelbase / (turn_radius - p_.track / 2));
    const double outer = std::atan(p_.wheelbase / (turn_radius + p_.track / 2));
    const double sign = delta > 0 ? 1 : -1;  // left turn: left wheel is inner
    left = sign * (delta > 0 ? inner : outer);
    right = sign * (delta > 0 ? outer : inner);
  }
  d->ctrl[steer_act_[0]] = left;
  d->ctrl[steer_act_[1]] = right;
  const double v = forward_speed(d);
  const double r = p_.wheel_radius;
  const double drive = c.throttle * p_.mass * p_.drive_accel / 2 * r * std::max(0.0, 1 - std::abs(v) / p_.top_speed);
  const double brake = c.brake * p_.mass * p_.brake_decel / 4 * r;
  for (int w = 0; w < 4; ++w) {
    const double omega = d->qvel[spin_dof_[w]];
    double torque = -brake * std::tanh(omega / 0.5);
    if (w >= 2) torque += drive;
    d->ctrl[torque_act_[w]] = torque;
  }
  (void)m;
}

void EgoVehicle::Place(const mjModel* m, mjData* d, double x, double y, double yaw) const {
  mj_resetData(m, d);
  d->qpos[qpos_adr_ + 0] = x;
  d->qpos[qpos_adr_ + 1] = y;
  d->qpos[qpos_adr_ + 2] = p_.wheel_radius + 0.1;
  d->qpos[qpos_adr_ + 3] = std::cos(yaw / 2);
  d->qpos[qpos_adr_ + 4] = 0;
  d->qpos[qpos_adr_ + 5] = 0;
  d->qpos[qpos_adr_ + 6] = std::sin(yaw / 2);
}

double EgoVehicle::yaw(const mjData* d) const {
  const double* R = d->xmat + 9 * body_;
  return std::atan2(R[3], R[0]);  // x axis of the body in the world
}

double EgoVehicle::forward_speed(const mjData* d) const { return d->sensordata[vel_adr_]; }
double EgoVehicle::lateral_speed(const mjData* d) const { return d->sensordata[vel_adr_ + 1]; }

}  // namespace carnet::envs
