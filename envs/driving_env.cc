#include "envs/driving_env.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "absl/strings/str_cat.h"
#include "core/seeding.h"
#include "core/status_macros.h"
#include "envs/autopilot.h"
#include "envs/offscreen_renderer.h"
#include "envs/road_graph.h"
#include "envs/traffic.h"

namespace carnet::envs {

RewardTerms ComputeReward(const RewardInput& in) {
  RewardTerms t;
  const double r_coll = in.collision ? -1.0 : 0.0;
  const double r_fast = in.speed > in.desired_speed ? -1.0 : 0.0;
  const double r_out = in.out_of_lane ? -1.0 : 0.0;
  const double r_lat = -std::abs(in.steer) * in.speed * in.speed;
  t.collision = 200 * r_coll;
  t.speed = in.v_lon;
  t.fast = 10 * (in.speed / in.desired_speed) * r_fast;
  t.out = 40 * r_out;
  t.steer = -5 * in.steer * in.steer;
  t.lateral = 0.2 * r_lat;
  t.constant = -0.1;
  t.total = t.collision + t.speed + t.fast + t.out + t.steer + t.lateral + t.constant;
  return t;
}

namespace {
constexpr double kWaypointSpacing = 5.0;
constexpr int kNoiseTable = 1 << 18;
const char* ClassName(uint8_t c) {
  static const char* const kNames[] = {"other", "road", "lane_marking", "sidewalk", "building",
                                       "vehicle", "pedestrian", "traffic_light"};
  return c < 8 ? kNames[c] : "other";
}
}  // namespace

struct DrivingEnv::State {
  std::unique_ptr<World> world;
  std::unique_ptr<OffscreenRenderer> renderer;
  std::unique_ptr<TrafficLights> lights;
  std::unique_ptr<Traffic> traffic;
  std::unique_ptr<Autopilot> autopilot;
  std::vector<int> cameras;
  std::vector<std::string> sensor_names;
  std::vector<int> route;
  Path path;
  PathPose pose;
  int step = 0;
  double time = 0;
  Controls applied, desired;
  bool collided = false;
  std::string collided_with;
  std::vector<int8_t> noise;
  std::mt19937_64 noise_rng;
  std::vector<uint8_t> rgb_scratch;
  std::vector<int32_t> id_scratch;
  double waypoint_distance = 0;
  Vec2 waypoint_dir{1, 0};
  int lane = -1;
  int lane_light = 0;
};

DrivingEnv::DrivingEnv(const EnvConfig& config) : config_(config), state_(std::make_unique<State>()) {}
DrivingEnv::~DrivingEnv() = default;

absl::StatusOr<std::unique_ptr<DrivingEnv>> DrivingEnv::Create(const EnvConfig& config) {
  if (config.cameras.empty() && config.render) {
    return absl::InvalidArgumentError("EnvConfig.cameras: at least one camera when render is on");
  }
  if (config.width <= 0 || config.height <= 0) {
    return absl::InvalidArgumentError(absl::StrCat("EnvConfig.width/height: bad size ", config.width, "x", config.height));
  }
  if (config.control_dt <= 0 || config.physics_dt <= 0 || config.control_dt < config.physics_dt) {
    return absl::InvalidArgumentError(absl::StrCat("EnvConfig.control_dt ", config.control_dt,
                                                   " must be >= physics_dt ", config.physics_dt, " > 0"));
  }
  std::unique_ptr<DrivingEnv> env(new DrivingEnv(config));
  State& s = *env->state_;
  ASSIGN_OR_RETURN(TownSpec spec, LoadTownSpec(config.town));
  ASSIGN_OR_RETURN(Appearance appearance, LoadAppearance(config.appearance));
  ASSIGN_OR_RETURN(Town town, BuildTown(spec, config.layout_seed));
  WorldOptions wo;
  wo.num_traffic = config.traffic_vehicles >= 0 ? config.traffic_vehicles : spec.traffic_vehicles;
  wo.image_width = config.width;
  wo.image_height = config.height;
  wo.physics_dt = config.physics_dt;
  ASSIGN_OR_RETURN(s.world, World::Create(std::move(town), std::move(appearance), wo));
  for (const std::string& name : config.cameras) {
    const int id = s.world->ego_camera(name);
    if (id < 0) {
      return absl::InvalidArgumentError(absl::StrCat("EnvConfig.cameras: unknown camera \"", name,
                                                     "\" (front, left, right, rear)"));
    }
    s.cameras.push_back(id);
  }
  if (config.render) {
    RenderOptions ro;
    ro.width = config.width;
    ro.height = config.height;
    ro.skybox = true;
    ro.fog = true;
    ro.cull_distance = config.cull_distance;
    ASSIGN_OR_RETURN(s.renderer, OffscreenRenderer::Create(s.world->model(), ro));
  }
  const Town& t = s.world->town();
  s.lights = std::make_unique<TrafficLights>(&t);
  s.traffic = std::make_unique<Traffic>(&t, wo.num_traffic);
  AutopilotParams ap;
  ap.dt = config.control_dt;
  ap.cruise_speed = std::min(ap.cruise_speed, 0.85 * spec.speed_limit_kmh / 3.6);
  s.autopilot = std::make_unique<Autopilot>(ap, wo.vehicle.wheelbase, wo.vehicle.max_steer);
  s.sensor_names = {"throttle", "steer", "brake", "speed", "accel_x", "accel_y", "accel_z",
                    "gyro_x", "gyro_y", "gyro_z", "desired_throttle", "desired_steer", "desired_brake",
                    "lane_offset", "heading_error", "waypoint_distance", "traffic_light"};
  for (int i = 0; i < config.lidar_rays; ++i) s.sensor_names.push_back(absl::StrCat("lidar_", i));
  // Camera noise: a fixed table of Gaussian grey-level offsets read at a
  // random start per frame (cheap, and deterministic given the seed).
  const double noise_std = s.world->appearance().camera_noise_std;
  if (noise_std > 0) {
    std::mt19937_64 rng(DeriveSeed(0, "camera_noise/" + s.world->appearance().name));
    std::normal_distribution<double> normal(0.0, noise_std);
    s.noise.resize(kNoiseTable + static_cast<size_t>(config.width) * config.height * 3);
    for (int8_t& v : s.noise) v = static_cast<int8_t>(std::clamp(std::lround(normal(rng)), -127L, 127L));
  }
  s.rgb_scratch.resize(static_cast<size_t>(config.width) * config.height * 3);
  s.id_scratch.resize(static_cast<size_t>(config.width) * config.height);
  return env;
}

const std::vector<std::string>& DrivingEnv::sensor_names() const { return state_->sensor_names; }
double DrivingEnv::route_progress() const { return state_->pose.s; }
double DrivingEnv::route_length() const { return state_->path.length(); }
int DrivingEnv::step_count() const { return state_->step; }
const World& DrivingEnv::world() const { return *state_->world; }
const std::vector<int>& DrivingEnv::route() const { return state_->route; }
Controls DrivingEnv::AutopilotControls() const { return state_->desired; }

absl::StatusOr<Observation> DrivingEnv::Reset(uint64_t seed) {
  State& s = *state_;
  SeedTree seeds(seed);
  std::mt19937_64 route_rng = seeds.Rng("route");
  std::mt19937_64 traffic_rng = seeds.Rng("traffic");
  std::mt19937_64 light_rng = seeds.Rng("lights");
  s.noise_rng = seeds.Rng("camera_noise");
  const Town& town = s.world->town();
  ASSIGN_OR_RETURN(s.route, RandomRoute(town.graph, route_rng, config_.route_min_length, config_.route_max_length));
  s.path = Path(town.graph, s.route);
  const double start = 3.0;
  const Vec2 p = s.path.PointAt(start);
  const EgoVehicle& ego = s.world->ego();
  mjModel* m = s.world->model();
  mjData* d = s.world->data();
  ego.Place(m, d, p.x, p.y, s.path.HeadingAt(start));
  s.lights->Reset(light_rng);
  s.traffic->Reset(traffic_rng, p);
  s.traffic->WriteMocap(d, s.world->traffic_mocap());
  s.lights->Paint(m, s.world->lamp_geoms(), 0);
  s.autopilot->Reset();
  s.step = 0;
  s.time = 0;
  s.applied = Controls();
  s.collided = false;
  s.collided_with.clear();
  s.pose = s.path.Project(p);
  mj_forward(m, d);
  Observation obs;
  RETURN_IF_ERROR(Observe(&obs));
  return obs;
}

absl::StatusOr<Observation> DrivingEnv::PlaceEgo(double x, double y, double yaw, double speed) {
  State& s = *state_;
  mjModel* m = s.world->model();
  mjData* d = s.world->data();
  const EgoVehicle& ego = s.world->ego();
  ego.Place(m, d, x, y, yaw);
  s.traffic->WriteMocap(d, s.world->traffic_mocap());
  // Moving along the heading, wheels rolling with it.
  const int root = m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, "ego_root")];
  d->qvel[root] = speed * std::cos(yaw);
  d->qvel[root + 1] = speed * std::sin(yaw);
  for (const char* w : {"fl", "fr", "rl", "rr"}) {
    const int j = mj_name2id(m, mjOBJ_JOINT, absl::StrCat("ego_spin_", w).c_str());
    d->qvel[m->jnt_dofadr[j]] = speed / ego.params().wheel_radius;
  }
  mj_forward(m, d);
  s.pose = s.path.Project({x, y});
  Observation obs;
  RETURN_IF_ERROR(Observe(&obs));
  return obs;
}

absl::Status DrivingEnv::Observe(Observation* obs) {
  State& s = *state_;
  const mjModel* m = s.world->model();
  mjData* d = s.world->data();
  const EgoVehicle& ego = s.world->ego();
  const Town& town = s.world->town();
  const Vec2 pos{ego.x(d), ego.y(d)};
  const double yaw = ego.yaw(d);
  const double fwd = ego.forward_speed(d), lat = ego.lateral_speed(d);
  const double speed = std::hypot(fwd, lat);

  s.pose = s.path.Project(pos, s.pose.segment);
  const double heading_error = WrapAngle(yaw - s.pose.heading);
  // The next waypoint: route points every 5 m, at least 1 m ahead.
  double s_wp = (std::floor(s.pose.s / kWaypointSpacing) + 1) * kWaypointSpacing;
  if (s_wp - s.pose.s < 1.0) s_wp += kWaypointSpacing;
  const Vec2 wp = s.path.PointAt(std::min(s_wp, s.path.length()));
  s.waypoint_distance = (wp - pos).Norm();
  s.waypoint_dir = s.waypoint_distance > 1e-6 ? (wp - pos).Unit() : Vec2{std::cos(yaw), std::sin(yaw)};

  // The first light ahead on the route within 50 m.
  const int lane_index = s.path.LaneIndexAt(s.pose.s);
  s.lane = s.route[lane_index];
  s.lane_light = s.lights->LaneState(s.lane, s.time);
  int light_state = kLightNone;
  double stop_distance = 1e9;
  for (int j = lane_index; j < static_cast<int>(s.route.size()); ++j) {
    const double ahead = s.path.LaneEnd(j) - s.pose.s;
    if (ahead > 50) break;
    const LightState st = s.lights->LaneState(s.route[j], s.time);
    if (st == kLightNone) continue;
    light_state = st;
    // Stop for red, and for yellow unless too close to stop comfortably.
    const double to_line = ahead - ego.params().wheelbase / 2 - 1.0;
    if (st == kLightRed || (st == kLightYellow && to_line > speed * speed / (2 * 4.0))) stop_distance = to_line;
    break;
  }
  // Turning left across the other direction: wait at the line for a gap.
  if (lane_index + 1 < static_cast<int>(s.route.size()) && town.graph.lanes[s.lane].street >= 0 &&
      IsLeftTurn(town.graph.lanes[s.route[lane_index + 1]])) {
    const double to_line = s.path.LaneEnd(lane_index) - s.pose.s - ego.params().wheelbase / 2 - 1.0;
    if (to_line < 15 && OncomingTraffic(pos, yaw, s.traffic->agents(), -1)) {
      stop_distance = std::min(stop_distance, to_line);
    }
  }
  AutopilotInput in;
  in.path = &s.path;
  in.pose = s.pose;
  in.pos = pos;
  in.yaw = yaw;
  in.speed = fwd;
  in.stop_distance = stop_distance;
  std::vector<Vec2> ahead;
  for (int k = 0; k <= 30; ++k) ahead.push_back(s.path.PointAt(s.pose.s + k));
  in.gap_ahead = PathGap(ahead, s.traffic->agents(), -1);
  s.desired = s.autopilot->Step(in);

  std::vector<float>& v = obs->sensors;
  v.clear();
  v.reserve(s.sensor_names.size());
  for (double x : {s.applied.throttle, s.applied.steer, s.applied.brake, speed}) v.push_back(static_cast<float>(x));
  for (int i = 0; i < 3; ++i) v.push_back(static_cast<float>(ego.accel(d)[i]));
  for (int i = 0; i < 3; ++i) v.push_back(static_cast<float>(ego.gyro(d)[i]));
  for (double x : {s.desired.throttle, s.desired.steer, s.desired.brake, s.pose.offset, heading_error,
                   s.waypoint_distance, static_cast<double>(light_state)}) {
    v.push_back(static_cast<float>(x));
  }
  // Lidar ring at 1 m height: solid statics (group 0) and cars (group 2).
  const mjtByte groups[mjNGROUP] = {1, 0, 1, 0, 0, 0};
  for (int i = 0; i < config_.lidar_rays; ++i) {
    const double a = yaw + 2 * M_PI * i / config_.lidar_rays;
    const mjtNum origin[3] = {pos.x, pos.y, 1.0};
    const mjtNum dir[3] = {std::cos(a), std::sin(a), 0};
    int geom = -1;
    const double hit = mj_ray(m, d, origin, dir, groups, 1, ego.body(), &geom);
    v.push_back(static_cast<float>(hit < 0 || hit > config_.lidar_range ? config_.lidar_range : hit));
  }
  if (config_.render) RenderCameras(obs);
  return absl::OkStatus();
}

void DrivingEnv::RenderCameras(Observation* obs) {
  State& s = *state_;
  mjData* d = s.world->data();
  const int w = config_.width, h = config_.height;
  const size_t pixels = static_cast<size_t>(w) * h;
  const Appearance& a = s.world->appearance();
  const size_t n = s.cameras.size();
  obs->gray.resize(n);
  obs->rgb.resize(config_.rgb ? n : 0);
  obs->seg.resize(config_.segmentation ? n : 0);
  s.renderer->UpdateScene(d);
  for (size_t c = 0; c < n; ++c) {
    uint8_t* rgb = s.rgb_scratch.data();
    if (config_.rgb) {
      obs->rgb[c].resize(pixels * 3);
      rgb = obs->rgb[c].data();
    }
    // Errors here are programming errors (ids and sizes were checked in Create).
    (void)s.renderer->Render(d, s.cameras[c], w, h, rgb, nullptr);
    if (a.blur_sigma > 0) {
      cv::Mat img(h, w, CV_8UC3, rgb);
      cv::GaussianBlur(img, img, cv::Size(0, 0), a.blur_sigma * w / 256.0);
    }
    if (!s.noise.empty()) {
      const int8_t* noise = s.noise.data() + s.noise_rng() % kNoiseTable;
      for (size_t i = 0; i < pixels * 3; ++i) rgb[i] = static_cast<uint8_t>(std::clamp(rgb[i] + noise[i], 0, 255));
    }
    obs->gray[c].resize(pixels);
    uint8_t* gray = obs->gray[c].data();
    for (size_t i = 0; i < pixels; ++i) {
      gray[i] = static_cast<uint8_t>((77 * rgb[3 * i] + 150 * rgb[3 * i + 1] + 29 * rgb[3 * i + 2] + 128) >> 8);
    }
    if (config_.segmentation) {
      (void)s.renderer->RenderGeomIds(d, s.cameras[c], w, h, s.id_scratch.data());
      obs->seg[c].resize(pixels);
      const std::vector<uint8_t>& cls = s.world->geom_class();
      for (size_t i = 0; i < pixels; ++i) {
        const int32_t g = s.id_scratch[i];
        obs->seg[c][i] = g < 0 ? uint8_t{kClassOther} : cls[g];
      }
    }
  }
}

absl::StatusOr<StepResult> DrivingEnv::Step(const Controls& controls) {
  State& s = *state_;
  mjModel* m = s.world->model();
  mjData* d = s.world->data();
  const EgoVehicle& ego = s.world->ego();
  const Town& town = s.world->town();
  StepResult result;
  s.applied = ClampControls(controls);

  // Traffic and lights advance at the control rate.
  const std::vector<TrafficCar> before = s.traffic->cars();
  s.time += config_.control_dt;
  Agent me;
  me.pos = {ego.x(d), ego.y(d)};
  me.yaw = ego.yaw(d);
  me.speed = ego.forward_speed(d);
  s.traffic->Step(config_.control_dt, s.time, *s.lights, me);
  s.traffic->WriteMocap(d, s.world->traffic_mocap());
  s.lights->Paint(m, s.world->lamp_geoms(), s.time);
  for (size_t i = 0; i < before.size(); ++i) {
    const Lane& from = town.graph.lanes[before[i].lane];
    if (s.traffic->cars()[i].lane != before[i].lane && from.street >= 0 &&
        s.lights->LaneState(before[i].lane, s.time - config_.control_dt) == kLightRed) {
      ++result.info.traffic_lane_violations;
    }
  }

  const int substeps = static_cast<int>(std::lround(config_.control_dt / config_.physics_dt));
  bool collision = false;
  for (int k = 0; k < substeps; ++k) {
    ego.Apply(m, d, s.applied);
    mj_step(m, d);
    for (int c = 0; c < d->ncon; ++c) {
      const mjContact& con = d->contact[c];
      if (con.geom1 == ego.chassis_geom() || con.geom2 == ego.chassis_geom()) {
        const int other = con.geom1 == ego.chassis_geom() ? con.geom2 : con.geom1;
        if (!collision) result.info.collided_with = ClassName(s.world->geom_class()[other]);
        collision = true;
      }
    }
  }
  ++s.step;
  RETURN_IF_ERROR(Observe(&result.observation));

  const double fwd = ego.forward_speed(d), lat = ego.lateral_speed(d);
  const double yaw = ego.yaw(d);
  const double speed = std::hypot(fwd, lat);
  const Vec2 velocity{fwd * std::cos(yaw) - lat * std::sin(yaw), fwd * std::sin(yaw) + lat * std::cos(yaw)};
  const double heading_error = WrapAngle(yaw - s.pose.heading);
  const bool out_of_lane = std::abs(s.pose.offset) > config_.out_of_lane_offset || std::abs(heading_error) > M_PI / 2;
  RewardInput ri;
  ri.collision = collision;
  ri.out_of_lane = out_of_lane;
  ri.v_lon = velocity.Dot(s.waypoint_dir);
  ri.speed = speed;
  ri.steer = s.applied.steer;
  ri.desired_speed = config_.desired_speed_kmh / 3.6;
  result.info.reward = ComputeReward(ri);
  result.reward = result.info.reward.total;
  if (collision) {
    result.info.done_reason = "collision";
  } else if (out_of_lane) {
    result.info.done_reason = "out_of_lane";
  } else if (s.path.length() - s.pose.s < 3.0) {
    result.info.done_reason = "goal";
  } else if (s.step >= config_.max_steps) {
    result.info.done_reason = "step_limit";
  }
  result.done = !result.info.done_reason.empty();
  result.info.step = s.step;
  result.info.x = ego.x(d);
  result.info.y = ego.y(d);
  result.info.yaw = yaw;
  result.info.speed = speed;
  result.info.lane = s.lane;
  result.info.lane_light = s.lane_light;
  return result;
}

}  // namespace carnet::envs
