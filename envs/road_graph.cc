#include "envs/road_graph.h"

#include <algorithm>
#include <limits>
#include <queue>

#include "absl/strings/str_cat.h"

namespace carnet::envs {

double WrapAngle(double a) {
  while (a > M_PI) a -= 2 * M_PI;
  while (a <= -M_PI) a += 2 * M_PI;
  return a;
}

std::vector<double> ArcLengths(const std::vector<Vec2>& points) {
  std::vector<double> s(points.size(), 0.0);
  for (size_t i = 1; i < points.size(); ++i) s[i] = s[i - 1] + (points[i] - points[i - 1]).Norm();
  return s;
}

std::vector<Vec2> Resample(const std::vector<Vec2>& polyline, double step) {
  if (polyline.size() < 2) return polyline;
  const std::vector<double> s = ArcLengths(polyline);
  const double total = s.back();
  const int n = std::max(1, static_cast<int>(std::round(total / step)));
  std::vector<Vec2> out;
  out.reserve(n + 1);
  size_t seg = 0;
  for (int i = 0; i <= n; ++i) {
    const double target = total * i / n;
    while (seg + 2 < polyline.size() && s[seg + 1] < target) ++seg;
    const double len = s[seg + 1] - s[seg];
    const double t = len > 0 ? std::clamp((target - s[seg]) / len, 0.0, 1.0) : 0.0;
    out.push_back(polyline[seg] + (polyline[seg + 1] - polyline[seg]) * t);
  }
  return out;
}

Path::Path(const RoadGraph& graph, const std::vector<int>& lanes) : lanes_(lanes) {
  for (int id : lanes) {
    const Lane& lane = graph.lanes[id];
    for (size_t i = 0; i < lane.points.size(); ++i) {
      // Consecutive lanes share their joining point.
      if (!points_.empty() && i == 0 && (lane.points[0] - points_.back()).Norm() < 1e-6) continue;
      points_.push_back(lane.points[i]);
    }
    s_ = ArcLengths(points_);
    lane_end_.push_back(s_.empty() ? 0 : s_.back());
  }
}

int Path::SegmentAt(double s) const {
  if (points_.size() < 2) return 0;
  const auto it = std::upper_bound(s_.begin(), s_.end(), s);
  const int i = static_cast<int>(it - s_.begin()) - 1;
  return std::clamp(i, 0, static_cast<int>(points_.size()) - 2);
}

Vec2 Path::PointAt(double s) const {
  if (points_.size() < 2) return points_.empty() ? Vec2{} : points_[0];
  s = std::clamp(s, 0.0, length());
  const int i = SegmentAt(s);
  const double len = s_[i + 1] - s_[i];
  const double t = len > 0 ? (s - s_[i]) / len : 0;
  return points_[i] + (points_[i + 1] - points_[i]) * t;
}

double Path::HeadingAt(double s) const {
  if (points_.size() < 2) return 0;
  const int i = SegmentAt(std::clamp(s, 0.0, length()));
  const Vec2 d = points_[i + 1] - points_[i];
  return std::atan2(d.y, d.x);
}

PathPose Path::Project(Vec2 p, int hint, int back, int ahead) const {
  PathPose best;
  if (points_.size() < 2) return best;
  const int last = static_cast<int>(points_.size()) - 2;
  int lo = 0, hi = last;
  if (hint >= 0) {
    lo = std::max(0, hint - back);
    hi = std::min(last, hint + ahead);
  }
  double best_d2 = std::numeric_limits<double>::infinity();
  for (int i = lo; i <= hi; ++i) {
    const Vec2 a = points_[i], d = points_[i + 1] - points_[i];
    const double len2 = d.Dot(d);
    const double t = len2 > 0 ? std::clamp((p - a).Dot(d) / len2, 0.0, 1.0) : 0.0;
    const Vec2 q = a + d * t;
    const double d2 = (p - q).Dot(p - q);
    if (d2 < best_d2) {
      best_d2 = d2;
      best.segment = i;
      best.s = s_[i] + t * std::sqrt(len2);
      best.heading = std::atan2(d.y, d.x);
      const double cross = d.Unit().Cross(p - q);
      best.offset = (cross >= 0 ? 1 : -1) * std::sqrt(d2);
    }
  }
  return best;
}

int Path::LaneIndexAt(double s) const {
  for (size_t i = 0; i < lane_end_.size(); ++i) {
    if (s <= lane_end_[i]) return static_cast<int>(i);
  }
  return lane_end_.empty() ? 0 : static_cast<int>(lane_end_.size()) - 1;
}

absl::StatusOr<std::vector<int>> ShortestRoute(const RoadGraph& graph, int from_lane, int to_lane) {
  const int n = static_cast<int>(graph.lanes.size());
  if (from_lane < 0 || from_lane >= n || to_lane < 0 || to_lane >= n) {
    return absl::InvalidArgumentError(
        absl::StrCat("ShortestRoute: lane ", from_lane, " or ", to_lane, " not in [0, ", n, ")"));
  }
  std::vector<double> dist(n, std::numeric_limits<double>::infinity());
  std::vector<int> prev(n, -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  dist[from_lane] = graph.lanes[from_lane].length();
  queue.push({dist[from_lane], from_lane});
  while (!queue.empty()) {
    const auto [d, u] = queue.top();
    queue.pop();
    if (d > dist[u]) continue;
    if (u == to_lane) break;
    for (int v : graph.lanes[u].next) {
      const double nd = d + graph.lanes[v].length();
      if (nd < dist[v]) {
        dist[v] = nd;
        prev[v] = u;
        queue.push({nd, v});
      }
    }
  }
  if (!std::isfinite(dist[to_lane])) {
    return absl::NotFoundError(absl::StrCat("ShortestRoute: lane ", to_lane,
                                            " unreachable from lane ", from_lane));
  }
  std::vector<int> route;
  for (int v = to_lane; v != -1; v = prev[v]) route.push_back(v);
  std::reverse(route.begin(), route.end());
  return route;
}

absl::StatusOr<std::vector<int>> RandomRoute(const RoadGraph& graph, std::mt19937_64& rng,
                                             double min_length, double max_length) {
  std::vector<int> streets;
  for (size_t i = 0; i < graph.lanes.size(); ++i) {
    if (graph.lanes[i].street >= 0) streets.push_back(static_cast<int>(i));
  }
  if (streets.size() < 2) return absl::FailedPreconditionError("RandomRoute: fewer than 2 street lanes");
  std::vector<int> best;
  double best_miss = std::numeric_limits<double>::infinity();
  for (int attempt = 0; attempt < 20; ++attempt) {
    const int a = streets[rng() % streets.size()];
    const int b = streets[rng() % streets.size()];
    if (a == b) continue;
    auto route = ShortestRoute(graph, a, b);
    if (!route.ok()) continue;
    double length = 0;
    for (int l : *route) length += graph.lanes[l].length();
    const double miss = std::max({0.0, min_length - length, length - max_length});
    if (miss < best_miss) {
      best_miss = miss;
      best = *route;
    }
    if (miss == 0) break;
  }
  if (best.empty()) return absl::NotFoundError("RandomRoute: no connected pair of lanes found");
  return best;
}

}  // namespace carnet::envs
