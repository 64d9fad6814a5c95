// The Gym-like driving environment (CONTRACTS.md): a town with traffic and
// lights, the ego car under (throttle, steer, brake), cameras with
// grayscale / RGB / segmentation, the canonical sensor vector, and the
// paper's reward (SPEC 4) with its terms reported separately.
//
//   auto env = DrivingEnv::Create(config);          // builds town + renderer once
//   auto obs = (*env)->Reset(seed);                 // random route, traffic, lights
//   auto r = (*env)->Step((*env)->AutopilotControls());
//
// Same config + same seed => bitwise the same trajectory, images and sensors.
#ifndef CARNET_ENVS_DRIVING_ENV_H_
#define CARNET_ENVS_DRIVING_ENV_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "envs/vehicle.h"
#include "envs/world.h"

namespace carnet::envs {

struct EnvConfig {
  std::string town = "town01";          // envs/towns/<name>.json or a path
  std::string appearance = "default";   // envs/appearances/<name>.json or a path
  uint64_t layout_seed = 0;             // buildings and trees; the streets come from the spec
  int width = 256, height = 256;
  std::vector<std::string> cameras = {"front"};  // of front, left, right, rear
  bool rgb = false;                     // also return RGB frames
  bool segmentation = false;            // also return per-pixel class ids
  int lidar_rays = 16;
  double lidar_range = 50;              // metres
  int max_steps = 1000;                 // episode step limit
  double control_dt = 0.1;              // 10 Hz
  double physics_dt = 0.01;
  int traffic_vehicles = -1;            // -1: the town spec's number
  double route_min_length = 150, route_max_length = 500;  // metres
  double out_of_lane_offset = 1.75;     // |lane offset| beyond this (or heading off by > 90 deg) ends the episode
  double desired_speed_kmh = 30;        // S_des of the reward
  double cull_distance = 150;           // metres; geoms farther away are not drawn
  bool render = true;                   // false: physics and sensors only
};

struct Observation {
  // Per camera, in config order: height*width bytes (RGB: *3), row-major;
  // empty when config.render is false. seg holds class ids (town.h SegClass).
  std::vector<std::vector<uint8_t>> gray, rgb, seg;
  // In DrivingEnv::sensor_names() order. "throttle", "steer", "brake" are the
  // controls applied by the last Step (0 after Reset); "desired_*" are the
  // autopilot's controls for this state; "traffic_light" is the first light
  // on the route within 50 m (0 none, 1 green, 2 yellow, 3 red).
  std::vector<float> sensors;
};

// The reward's terms (SPEC 4), each already weighted; total is their sum.
struct RewardTerms {
  double collision = 0;  // 200 r_coll
  double speed = 0;      // v_lon
  double fast = 0;       // 10 (S/S_des) r_fast
  double out = 0;        // 40 r_out
  double steer = 0;      // -5 alpha^2
  double lateral = 0;    // 0.2 r_lat, r_lat = -|alpha| v^2
  double constant = -0.1;
  double total = 0;
};

struct StepInfo {
  RewardTerms reward;
  std::string done_reason;  // "", "collision", "out_of_lane", "goal", "step_limit"
  std::string collided_with;  // segmentation class of what the ego hit, e.g. "vehicle"
  int step = 0;
  double x = 0, y = 0, yaw = 0, speed = 0;
  int lane = -1;        // graph lane the ego is on (along its route)
  int lane_light = 0;   // LightState at the end of that lane (0: none)
  int traffic_lane_violations = 0;  // traffic cars that entered an intersection on red this step
};

struct StepResult {
  Observation observation;
  double reward = 0;
  bool done = false;
  StepInfo info;
};

// What the reward is computed from (exposed so the terms can be tested on
// hand-built situations).
struct RewardInput {
  bool collision = false;
  bool out_of_lane = false;
  double v_lon = 0;      // m/s along the direction to the next waypoint
  double speed = 0;      // m/s
  double steer = 0;      // applied steering control
  double desired_speed = 30 / 3.6;
};
RewardTerms ComputeReward(const RewardInput& in);

class DrivingEnv {
 public:
  static absl::StatusOr<std::unique_ptr<DrivingEnv>> Create(const EnvConfig& config);
  ~DrivingEnv();

  absl::StatusOr<Observation> Reset(uint64_t seed);
  absl::StatusOr<StepResult> Step(const Controls& controls);
  // The autopilot's controls for the current state (its PID advances once
  // per Step, so calling this is free of side effects).
  Controls AutopilotControls() const;

  const EnvConfig& config() const { return config_; }
  // "throttle","steer","brake","speed", IMU, desired controls, lane_offset,
  // heading_error, waypoint_distance, traffic_light, lidar_0.. (CONTRACTS.md).
  const std::vector<std::string>& sensor_names() const;
  // Route progress in metres and the route's length.
  double route_progress() const;
  double route_length() const;
  int step_count() const;
  // Places the ego at (x, y, yaw) with speed `speed` along its heading and
  // refreshes the observation: for tests that build situations by hand.
  absl::StatusOr<Observation> PlaceEgo(double x, double y, double yaw, double speed);
  // The compiled world (town, model, data); for tests and tools.
  const World& world() const;
  // The route as lane ids of world().town().graph.
  const std::vector<int>& route() const;

 private:
  struct State;
  explicit DrivingEnv(const EnvConfig& config);
  // Refreshes the situation on the route, the autopilot's controls, the
  // sensors and (when rendering) the camera frames.
  absl::Status Observe(Observation* obs);
  void RenderCameras(Observation* obs);
  EnvConfig config_;
  std::unique_ptr<State> state_;
};

}  // namespace carnet::envs

#endif  // CARNET_ENVS_DRIVING_ENV_H_
