// The road network as lanes: every street carries one lane per direction
// (right-hand traffic) and every intersection has connector lanes from each
// incoming lane to each outgoing lane but the U-turn. Routes are sequences
// of lanes; a Path is their concatenated centre line, with projection of a
// position onto it (lane offset, heading, arc length).
#ifndef CARNET_ENVS_ROAD_GRAPH_H_
#define CARNET_ENVS_ROAD_GRAPH_H_

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "absl/status/statusor.h"

namespace carnet::envs {

struct Vec2 {
  double x = 0, y = 0;
  Vec2 operator+(Vec2 o) const { return {x + o.x, y + o.y}; }
  Vec2 operator-(Vec2 o) const { return {x - o.x, y - o.y}; }
  Vec2 operator*(double s) const { return {x * s, y * s}; }
  double Dot(Vec2 o) const { return x * o.x + y * o.y; }
  double Cross(Vec2 o) const { return x * o.y - y * o.x; }
  double Norm() const { return std::hypot(x, y); }
  Vec2 Unit() const {
    const double n = Norm();
    return n > 0 ? Vec2{x / n, y / n} : Vec2{1, 0};
  }
  Vec2 Right() const { return {y, -x}; }  // rotated by -90 degrees
};

// Wraps an angle into (-pi, pi].
double WrapAngle(double a);

struct Lane {
  std::vector<Vec2> points;  // centre line, about 1 m apart
  std::vector<double> s;     // cumulative arc length at each point
  int street = -1;           // index of the street, -1 for an intersection connector
  int from_node = -1, to_node = -1;  // for connectors: both are the intersection node
  std::vector<int> next;     // lanes that may follow
  int light = -1;            // traffic light at the lane's end (street lanes only), -1 none
  int light_group = 0;       // which phase of that light lets this lane go
  double length() const { return s.empty() ? 0 : s.back(); }
};

struct RoadGraph {
  std::vector<Vec2> nodes;
  std::vector<Lane> lanes;
};

// Resamples a polyline to points `step` metres apart (ends kept).
std::vector<Vec2> Resample(const std::vector<Vec2>& polyline, double step);
std::vector<double> ArcLengths(const std::vector<Vec2>& points);

// Where a position lies relative to a path.
struct PathPose {
  double s = 0;          // arc length of the closest point
  double offset = 0;     // signed lateral distance, positive to the left
  double heading = 0;    // path direction at s (radians, world frame)
  int segment = 0;       // index of the closest segment (a hint for the next query)
};

// A route's centre line: the lanes of the route joined end to end.
class Path {
 public:
  Path() = default;
  Path(const RoadGraph& graph, const std::vector<int>& lanes);
  const std::vector<Vec2>& points() const { return points_; }
  const std::vector<int>& lanes() const { return lanes_; }
  double length() const { return s_.empty() ? 0 : s_.back(); }
  // Position and direction at arc length s (clamped to the path).
  Vec2 PointAt(double s) const;
  double HeadingAt(double s) const;
  // Closest point, searching segments from `hint - back` to `hint + ahead`
  // (the whole path when hint < 0).
  PathPose Project(Vec2 p, int hint = -1, int back = 20, int ahead = 60) const;
  // The route lane index (into lanes()) that contains arc length s.
  int LaneIndexAt(double s) const;
  // Arc length where route lane i ends.
  double LaneEnd(int i) const { return lane_end_[i]; }

 private:
  int SegmentAt(double s) const;
  std::vector<Vec2> points_;
  std::vector<double> s_;
  std::vector<int> lanes_;
  std::vector<double> lane_end_;
};

// Lane sequence from `from_lane` to `to_lane` (both included) with the
// fewest metres (Dijkstra); NotFound if unreachable.
absl::StatusOr<std::vector<int>> ShortestRoute(const RoadGraph& graph, int from_lane, int to_lane);

// A random route between two different street lanes whose length lies in
// [min_length, max_length] metres (best effort after a few draws).
absl::StatusOr<std::vector<int>> RandomRoute(const RoadGraph& graph, std::mt19937_64& rng,
                                             double min_length, double max_length);

}  // namespace carnet::envs

#endif  // CARNET_ENVS_ROAD_GRAPH_H_
