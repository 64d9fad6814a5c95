// Traffic lights (a fixed-cycle state machine per intersection, two phase
// groups) and traffic cars: kinematic lane followers that keep their
// distance to whatever is ahead and stop at red and yellow lights.
#ifndef CARNET_ENVS_TRAFFIC_H_
#define CARNET_ENVS_TRAFFIC_H_

#include <cstdint>
#include <random>
#include <vector>

#include <mujoco/mujoco.h>

#include "envs/road_graph.h"
#include "envs/town.h"

namespace carnet::envs {

enum LightState : int { kLightNone = 0, kLightGreen = 1, kLightYellow = 2, kLightRed = 3 };

class TrafficLights {
 public:
  explicit TrafficLights(const Town* town) : town_(town) {}
  // Random phase offsets per intersection.
  void Reset(std::mt19937_64& rng);
  // State of phase group `group` of light `light` at time t (s).
  LightState State(int light, int group, double t) const;
  // State at the end of a lane (kLightNone if it has no light).
  LightState LaneState(int lane, double t) const;
  // Colours the lamp geoms for time t.
  void Paint(mjModel* m, const std::vector<std::vector<int>>& lamp_geoms, double t) const;

 private:
  const Town* town_;
  std::vector<double> offsets_;
};

struct Agent {
  Vec2 pos;
  double yaw = 0, speed = 0;
};

// How far a car can drive along `path` (points 1 m apart, the first at the
// car's centre) before its body would touch another car's (each car is two
// discs along its heading): the arc length of the first blocked point, or
// infinity. `skip` is the car itself (-1: none).
double PathGap(const std::vector<Vec2>& path, const std::vector<Agent>& others, int skip);

// True when a moving car comes the other way within `range` metres ahead:
// a car turning left across its lane must wait.
bool OncomingTraffic(Vec2 pos, double yaw, const std::vector<Agent>& others, int skip, double range = 35.0);

// True for an intersection connector that turns left (counter-clockwise).
bool IsLeftTurn(const Lane& lane);

// A point and heading on a lane at arc length s (clamped).
Vec2 LanePoint(const Lane& lane, double s, double* heading);

struct TrafficCar {
  int lane = 0;
  int next = -1;  // the lane it will take after this one
  double s = 0, speed = 0;
  Agent agent;
};

class Traffic {
 public:
  Traffic(const Town* town, int num_cars) : town_(town), num_cars_(num_cars) {}
  // Spawns the cars on random street lanes, at least 15 m from each other
  // and from `keep_clear` (the ego's start).
  void Reset(std::mt19937_64& rng, Vec2 keep_clear);
  // Advances by dt at time t; `ego` is an obstacle too.
  void Step(double dt, double t, const TrafficLights& lights, const Agent& ego);
  void WriteMocap(mjData* d, const std::vector<int>& mocap_ids) const;
  const std::vector<TrafficCar>& cars() const { return cars_; }
  std::vector<Agent> agents() const;

 private:
  const Town* town_;
  int num_cars_;
  std::vector<TrafficCar> cars_;
  std::mt19937_64 rng_;
};

}  // namespace carnet::envs

#endif  // CARNET_ENVS_TRAFFIC_H_
