#include "envs/traffic.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace carnet::envs {

void TrafficLights::Reset(std::mt19937_64& rng) {
  const TownSpec& s = town_->spec;
  const double cycle = 2 * (s.light_green_s + s.light_yellow_s + s.light_all_red_s);
  offsets_.clear();
  for (size_t i = 0; i < town_->lights.size(); ++i) {
    offsets_.push_back(std::uniform_real_distribution<double>(0, cycle)(rng));
  }
}

LightState TrafficLights::State(int light, int group, double t) const {
  const TownSpec& s = town_->spec;
  const double half = s.light_green_s + s.light_yellow_s + s.light_all_red_s;
  double phase = std::fmod(t + offsets_[light] + (group == 1 ? half : 0.0), 2 * half);
  if (phase < s.light_green_s) return kLightGreen;
  if (phase < s.light_green_s + s.light_yellow_s) return kLightYellow;
  return kLightRed;
}

LightState TrafficLights::LaneState(int lane, double t) const {
  const Lane& l = town_->graph.lanes[lane];
  if (l.light < 0) return kLightNone;
  return State(l.light, l.light_group, t);
}

void TrafficLights::Paint(mjModel* m, const std::vector<std::vector<int>>& lamp_geoms, double t) const {
  for (size_t li = 0; li < lamp_geoms.size(); ++li) {
    for (size_t k = 0; k < lamp_geoms[li].size(); ++k) {
      const LightState st = State(static_cast<int>(li), town_->lights[li].groups[k], t);
      float* rgba = m->geom_rgba + 4 * lamp_geoms[li][k];
      rgba[0] = st == kLightGreen ? 0.1f : 1.0f;
      rgba[1] = st == kLightRed ? 0.1f : (st == kLightYellow ? 0.8f : 1.0f);
      rgba[2] = 0.1f;
      rgba[3] = 1.0f;
    }
  }
}

double PathGap(const std::vector<Vec2>& path, const std::vector<Agent>& others, int skip) {
  constexpr double kDiscOffset = 1.3, kClearance = 1.1 + 1.0;  // disc radius + own half-width
  for (size_t k = 1; k < path.size(); ++k) {
    for (size_t i = 0; i < others.size(); ++i) {
      if (static_cast<int>(i) == skip) continue;
      const Vec2 h{std::cos(others[i].yaw), std::sin(others[i].yaw)};
      for (double side : {-1.0, 1.0}) {
        if ((path[k] - (others[i].pos + h * (side * kDiscOffset))).Norm() < kClearance) {
          return static_cast<double>(k);
        }
      }
    }
  }
  return std::numeric_limits<double>::infinity();
}

bool OncomingTraffic(Vec2 pos, double yaw, const std::vector<Agent>& others, int skip, double range) {
  const Vec2 fwd{std::cos(yaw), std::sin(yaw)};
  for (size_t i = 0; i < others.size(); ++i) {
    if (static_cast<int>(i) == skip) continue;
    const Vec2 rel = others[i].pos - pos;
    const double ahead = rel.Dot(fwd), lateral = std::abs(fwd.Cross(rel));
    if (std::cos(WrapAngle(others[i].yaw - yaw)) < -0.5 && ahead > -2 && ahead < range && lateral < 9 &&
        others[i].speed > 1.0) {
      return true;
    }
  }
  return false;
}

bool IsLeftTurn(const Lane& lane) {
  if (lane.street >= 0 || lane.points.size() < 3) return false;
  const size_t n = lane.points.size();
  const Vec2 a = lane.points[1] - lane.points[0], b = lane.points[n - 1] - lane.points[n - 2];
  return WrapAngle(std::atan2(b.y, b.x) - std::atan2(a.y, a.x)) > 0.5;
}

Vec2 LanePoint(const Lane& lane, double s, double* heading) {
  const size_t n = lane.points.size();
  s = std::clamp(s, 0.0, lane.length());
  size_t i = std::upper_bound(lane.s.begin(), lane.s.end(), s) - lane.s.begin();
  i = std::clamp<size_t>(i, 1, n - 1);
  const Vec2 a = lane.points[i - 1], b = lane.points[i];
  const double len = lane.s[i] - lane.s[i - 1];
  const double t = len > 0 ? (s - lane.s[i - 1]) / len : 0;
  if (heading != nullptr) *heading = std::atan2(b.y - a.y, b.x - a.x);
  return a + (b - a) * t;
}

void Traffic::Reset(std::mt19937_64& rng, Vec2 keep_clear) {
  rng_ = std::mt19937_64(rng());
  cars_.clear();
  std::vector<int> streets;
  for (size_t i = 0; i < town_->graph.lanes.size(); ++i) {
    if (town_->graph.lanes[i].street >= 0) streets.push_back(static_cast<int>(i));
  }
  for (int attempt = 0; attempt < num_cars_ * 50 && static_cast<int>(cars_.size()) < num_cars_; ++attempt) {
    TrafficCar car;
    car.lane = streets[rng_() % streets.size()];
    const Lane& lane = town_->graph.lanes[car.lane];
    car.s = std::uniform_real_distribution<double>(3, std::max(3.0, lane.length() - 3))(rng_);
    car.agent.pos = LanePoint(lane, car.s, &car.agent.yaw);
    car.next = lane.next[rng_() % lane.next.size()];
    bool clear = (car.agent.pos - keep_clear).Norm() > 15;
    for (const TrafficCar& o : cars_) clear = clear && (o.agent.pos - car.agent.pos).Norm() > 15;
    if (clear) cars_.push_back(car);
  }
}

std::vector<Agent> Traffic::agents() const {
  std::vector<Agent> a;
  for (const TrafficCar& c : cars_) a.push_back(c.agent);
  return a;
}

void Traffic::Step(double dt, double t, const TrafficLights& lights, const Agent& ego) {
  std::vector<Agent> others = agents();
  others.push_back(ego);
  const double limit = town_->spec.speed_limit_kmh / 3.6 * 0.8;
  for (size_t i = 0; i < cars_.size(); ++i) {
    TrafficCar& car = cars_[i];
    const Lane& lane = town_->graph.lanes[car.lane];
    double target = lane.street >= 0 ? limit : 5.0;
    // The next 25 m of this car's own path.
    std::vector<Vec2> ahead;
    for (int k = 0; k <= 25; ++k) {
      const double at = car.s + k;
      ahead.push_back(at <= lane.length() ? LanePoint(lane, at, nullptr)
                                          : LanePoint(town_->graph.lanes[car.next], at - lane.length(), nullptr));
    }
    const double gap = PathGap(ahead, others, static_cast<int>(i));
    if (std::isfinite(gap)) target = std::min(target, std::sqrt(2 * 2.5 * std::max(0.0, gap - 4.0)));
    const LightState light = lights.LaneState(car.lane, t);
    const double to_stop = lane.length() - car.s - 1.0;
    const bool yield = to_stop < 15 && IsLeftTurn(town_->graph.lanes[car.next]) &&
                       OncomingTraffic(car.agent.pos, car.agent.yaw, others, static_cast<int>(i));
    if (light == kLightRed || yield || (light == kLightYellow && to_stop > car.speed * car.speed / (2 * 4.0))) {
      target = std::min(target, std::sqrt(2 * 2.5 * std::max(0.0, to_stop)));
    }
    car.speed = std::clamp(target, car.speed - 6.0 * dt, car.speed + 2.0 * dt);
    car.speed = std::max(0.0, car.speed);
    car.s += car.speed * dt;
    while (car.s > town_->graph.lanes[car.lane].length()) {
      const Lane& done = town_->graph.lanes[car.lane];
      car.s -= done.length();
      car.lane = car.next;
      const Lane& now = town_->graph.lanes[car.lane];
      car.next = now.next[rng_() % now.next.size()];
    }
    car.agent.pos = LanePoint(town_->graph.lanes[car.lane], car.s, &car.agent.yaw);
    car.agent.speed = car.speed;
    others[i] = car.agent;
  }
}

void Traffic::WriteMocap(mjData* d, const std::vector<int>& mocap_ids) const {
  for (size_t i = 0; i < mocap_ids.size(); ++i) {
    double* pos = d->mocap_pos + 3 * mocap_ids[i];
    double* quat = d->mocap_quat + 4 * mocap_ids[i];
    if (i < cars_.size()) {
      pos[0] = cars_[i].agent.pos.x;
      pos[1] = cars_[i].agent.pos.y;
      pos[2] = 0;
      quat[0] = std::cos(cars_[i].agent.yaw / 2);
      quat[1] = quat[2] = 0;
      quat[3] = std::sin(cars_[i].agent.yaw / 2);
    } else {  // unused cars stay parked far outside the town
      pos[0] = -1000.0 - 10.0 * i;
      pos[1] = -1000;
      pos[2] = 0;
    }
  }
}

}  // namespace carnet::envs
