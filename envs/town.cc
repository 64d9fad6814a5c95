#include "envs/town.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/atomic_file.h"
#include "core/json_fields.h"
#include "core/seeding.h"
#include "core/user_path.h"
#include "core/status_macros.h"
#include "nlohmann/json.hpp"

namespace carnet::envs {
namespace {

using nlohmann::json;

absl::Status ReadColor(const JsonFields& f, const char* field, const std::string& what,
                       std::array<float, 3>* out) {
  RETURN_IF_ERROR(f.Read(field, out, /*required=*/true));
  for (float v : *out) {
    if (v < 0 || v > 1) {
      return absl::InvalidArgumentError(
          absl::StrCat(what, ": field \"", field, "\" has a component ", v, " outside [0, 1]"));
    }
  }
  return absl::OkStatus();
}

std::string Rgb(const std::array<float, 3>& c) { return absl::StrFormat("%.3f %.3f %.3f", c[0], c[1], c[2]); }

absl::StatusOr<std::string> ResolveSpecPath(const std::string& name_or_path, const char* dir) {
  if (name_or_path.find('/') != std::string::npos ||
      (name_or_path.size() > 5 && name_or_path.substr(name_or_path.size() - 5) == ".json")) {
    return name_or_path;
  }
  return FromRunfiles(absl::StrCat("envs/", dir, "/", name_or_path, ".json"));
}

// Town and appearance specs share this: the parser's own message names the
// offset, `what` names the file.
absl::StatusOr<json> ParseJson(const std::string& json_text, const std::string& what) {
  try {
    return json::parse(json_text);
  } catch (const std::exception& e) {
    return absl::InvalidArgumentError(absl::StrCat(what, ": not JSON: ", e.what()));
  }
}

// A finite number within [min, max]; errors name the file and field.
absl::Status InRange(const std::string& what, const char* field, double v, double min, double max) {
  if (!(v >= min && v <= max)) {  // also false for NaN
    return absl::InvalidArgumentError(
        absl::StrCat(what, ": field \"", field, "\" is ", v, ", outside [", min, ", ", max, "]"));
  }
  return absl::OkStatus();
}

absl::Status InGrid(const std::string& what, const char* field, const std::array<int, 4>& street, const TownSpec& s) {
  for (int k = 0; k < 4; ++k) {
    const int limit = (k % 2 == 0 ? s.cols : s.rows) - 1;
    if (street[k] < 0 || street[k] > limit) {
      return absl::InvalidArgumentError(absl::StrCat(what, ": ", field, " {", street[0], ",", street[1], ",",
                                                     street[2], ",", street[3], "} is outside the ", s.cols, "x",
                                                     s.rows, " grid"));
    }
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status ValidateTownSpec(const TownSpec& s, const std::string& what) {
  // Bounds that keep the layout buildable and the world small enough to
  // simulate; the committed towns sit well inside them.
  RETURN_IF_ERROR(InRange(what, "cols", s.cols, 2, 30));
  RETURN_IF_ERROR(InRange(what, "rows", s.rows, 2, 30));
  RETURN_IF_ERROR(InRange(what, "block", s.block, 30, 500));
  RETURN_IF_ERROR(InRange(what, "lane_width", s.lane_width, 2, 10));
  RETURN_IF_ERROR(InRange(what, "sidewalk_width", s.sidewalk_width, 0, 10));
  RETURN_IF_ERROR(InRange(what, "intersection_margin", s.intersection_margin, 0, 20));
  if (s.block - 2 * (s.lane_width + s.intersection_margin) < 10) {
    return absl::InvalidArgumentError(absl::StrCat(
        what, ": block ", s.block, " leaves less than 10 m of street between intersections of half-size ",
        s.lane_width + s.intersection_margin));
  }
  RETURN_IF_ERROR(InRange(what, "buildings", s.buildings, 0, 2000));
  RETURN_IF_ERROR(InRange(what, "trees", s.trees, 0, 2000));
  RETURN_IF_ERROR(InRange(what, "traffic_vehicles", s.traffic_vehicles, 0, 200));
  RETURN_IF_ERROR(InRange(what, "building_min_size", s.building_min_size, 1, 200));
  RETURN_IF_ERROR(InRange(what, "building_max_size", s.building_max_size, s.building_min_size, 200));
  RETURN_IF_ERROR(InRange(what, "building_min_height", s.building_min_height, 1, 500));
  RETURN_IF_ERROR(InRange(what, "building_max_height", s.building_max_height, s.building_min_height, 500));
  RETURN_IF_ERROR(InRange(what, "speed_limit_kmh", s.speed_limit_kmh, 1, 200));
  RETURN_IF_ERROR(InRange(what, "light_green_s", s.light_green_s, 0.1, 600));
  RETURN_IF_ERROR(InRange(what, "light_yellow_s", s.light_yellow_s, 0, 600));
  RETURN_IF_ERROR(InRange(what, "light_all_red_s", s.light_all_red_s, 0, 600));
  for (const auto& street : s.removed) RETURN_IF_ERROR(InGrid(what, "removed_streets entry", street, s));
  for (const CurvedStreet& c : s.curved) {
    RETURN_IF_ERROR(
        InGrid(what, "curved_streets street", {c.from_col, c.from_row, c.to_col, c.to_row}, s));
    RETURN_IF_ERROR(InRange(what, "curved_streets bend", c.bend, -s.block / 2, s.block / 2));
  }
  return absl::OkStatus();
}

const char* ClassPrefix(SegClass c) {
  switch (c) {
    case kClassRoad: return "road";
    case kClassMarking: return "mark";
    case kClassSidewalk: return "walk";
    case kClassBuilding: return "bldg";
    case kClassVehicle: return "veh";
    case kClassPedestrian: return "ped";
    case kClassTrafficLight: return "light";
    default: return "other";
  }
}

SegClass ClassOfGeomName(const std::string& name) {
  const std::string prefix = name.substr(0, name.find('_'));
  for (SegClass c : {kClassRoad, kClassMarking, kClassSidewalk, kClassBuilding, kClassVehicle,
                     kClassPedestrian, kClassTrafficLight}) {
    if (prefix == ClassPrefix(c)) return c;
  }
  return kClassOther;
}

absl::StatusOr<TownSpec> ParseTownSpec(const std::string& json_text, const std::string& what) {
  ASSIGN_OR_RETURN(const json j, ParseJson(json_text, what));
  // Strict: a misspelt key is an error, not a silent default.
  const JsonFields f(j, what);
  RETURN_IF_ERROR(f.Check(
      {"name", "cols", "rows", "block", "lane_width", "sidewalk_width", "intersection_margin", "buildings",
       "building_min_size", "building_max_size", "building_min_height", "building_max_height", "trees",
       "traffic_vehicles", "speed_limit_kmh", "light_green_s", "light_yellow_s", "light_all_red_s",
       "removed_streets", "curved_streets"}));
  TownSpec s;
  RETURN_IF_ERROR(f.Read("name", &s.name, /*required=*/true));
  RETURN_IF_ERROR(f.Read("cols", &s.cols, /*required=*/true));
  RETURN_IF_ERROR(f.Read("rows", &s.rows, /*required=*/true));
  RETURN_IF_ERROR(f.Read("block", &s.block, /*required=*/true));
  RETURN_IF_ERROR(f.Read("lane_width", &s.lane_width));
  RETURN_IF_ERROR(f.Read("sidewalk_width", &s.sidewalk_width));
  RETURN_IF_ERROR(f.Read("intersection_margin", &s.intersection_margin));
  RETURN_IF_ERROR(f.Read("buildings", &s.buildings));
  RETURN_IF_ERROR(f.Read("building_min_size", &s.building_min_size));
  RETURN_IF_ERROR(f.Read("building_max_size", &s.building_max_size));
  RETURN_IF_ERROR(f.Read("building_min_height", &s.building_min_height));
  RETURN_IF_ERROR(f.Read("building_max_height", &s.building_max_height));
  RETURN_IF_ERROR(f.Read("trees", &s.trees));
  RETURN_IF_ERROR(f.Read("traffic_vehicles", &s.traffic_vehicles));
  RETURN_IF_ERROR(f.Read("speed_limit_kmh", &s.speed_limit_kmh));
  RETURN_IF_ERROR(f.Read("light_green_s", &s.light_green_s));
  RETURN_IF_ERROR(f.Read("light_yellow_s", &s.light_yellow_s));
  RETURN_IF_ERROR(f.Read("light_all_red_s", &s.light_all_red_s));
  RETURN_IF_ERROR(f.Read("removed_streets", &s.removed));
  ASSIGN_OR_RETURN(const auto curved, f.Array("curved_streets"));
  for (const auto& [c, where] : curved) {
    const JsonFields cf(*c, where);
    RETURN_IF_ERROR(cf.Check({"street", "bend"}));
    CurvedStreet cs;
    std::array<int, 4> ends{};
    RETURN_IF_ERROR(cf.Read("street", &ends, /*required=*/true));
    RETURN_IF_ERROR(cf.Read("bend", &cs.bend, /*required=*/true));
    cs.from_col = ends[0];
    cs.from_row = ends[1];
    cs.to_col = ends[2];
    cs.to_row = ends[3];
    s.curved.push_back(cs);
  }
  RETURN_IF_ERROR(ValidateTownSpec(s, what));
  return s;
}

absl::StatusOr<Appearance> ParseAppearance(const std::string& json_text, const std::string& what) {
  ASSIGN_OR_RETURN(const json j, ParseJson(json_text, what));
  const JsonFields f(j, what);
  RETURN_IF_ERROR(f.Check(
      {"name", "sky_top", "sky_horizon", "ground", "road", "marking", "sidewalk", "trunk", "crown", "pole",
       "light_diffuse", "light_ambient", "headlight_diffuse", "headlight_ambient", "haze_rgb", "light_dir",
       "buildings", "vehicles", "road_noise", "haze_start", "haze_end", "camera_noise_std", "blur_sigma"}));
  Appearance a;
  RETURN_IF_ERROR(f.Read("name", &a.name, /*required=*/true));
  RETURN_IF_ERROR(ReadColor(f, "sky_top", what, &a.sky_top));
  RETURN_IF_ERROR(ReadColor(f, "sky_horizon", what, &a.sky_horizon));
  RETURN_IF_ERROR(ReadColor(f, "ground", what, &a.ground));
  RETURN_IF_ERROR(ReadColor(f, "road", what, &a.road));
  RETURN_IF_ERROR(ReadColor(f, "marking", what, &a.marking));
  RETURN_IF_ERROR(ReadColor(f, "sidewalk", what, &a.sidewalk));
  RETURN_IF_ERROR(ReadColor(f, "trunk", what, &a.trunk));
  RETURN_IF_ERROR(ReadColor(f, "crown", what, &a.crown));
  RETURN_IF_ERROR(ReadColor(f, "pole", what, &a.pole));
  RETURN_IF_ERROR(ReadColor(f, "light_diffuse", what, &a.light_diffuse));
  RETURN_IF_ERROR(ReadColor(f, "light_ambient", what, &a.light_ambient));
  RETURN_IF_ERROR(ReadColor(f, "headlight_diffuse", what, &a.headlight_diffuse));
  RETURN_IF_ERROR(ReadColor(f, "headlight_ambient", what, &a.headlight_ambient));
  RETURN_IF_ERROR(ReadColor(f, "haze_rgb", what, &a.haze_rgb));
  RETURN_IF_ERROR(f.Read("light_dir", &a.light_dir, /*required=*/true));
  RETURN_IF_ERROR(f.Read("buildings", &a.buildings, /*required=*/true));
  RETURN_IF_ERROR(f.Read("vehicles", &a.vehicles, /*required=*/true));
  RETURN_IF_ERROR(f.Read("road_noise", &a.road_noise));
  RETURN_IF_ERROR(f.Read("haze_start", &a.haze_start));
  RETURN_IF_ERROR(f.Read("haze_end", &a.haze_end));
  RETURN_IF_ERROR(f.Read("camera_noise_std", &a.camera_noise_std));
  RETURN_IF_ERROR(f.Read("blur_sigma", &a.blur_sigma));
  if (a.buildings.empty() || a.vehicles.empty()) {
    return absl::InvalidArgumentError(absl::StrCat(what, ": \"buildings\" and \"vehicles\" palettes must be non-empty"));
  }
  if (a.haze_end <= a.haze_start) {
    return absl::InvalidArgumentError(absl::StrCat(what, ": haze_end ", a.haze_end, " <= haze_start ", a.haze_start));
  }
  RETURN_IF_ERROR(InRange(what, "road_noise", a.road_noise, 0, 1));
  RETURN_IF_ERROR(InRange(what, "haze_start", a.haze_start, 0, 1e4));
  RETURN_IF_ERROR(InRange(what, "haze_end", a.haze_end, 0, 1e4));
  RETURN_IF_ERROR(InRange(what, "camera_noise_std", a.camera_noise_std, 0, 100));
  RETURN_IF_ERROR(InRange(what, "blur_sigma", a.blur_sigma, 0, 20));
  for (int k = 0; k < 3; ++k) RETURN_IF_ERROR(InRange(what, "light_dir", a.light_dir[k], -1e3, 1e3));
  if (a.light_dir[0] == 0 && a.light_dir[1] == 0 && a.light_dir[2] == 0) {
    return absl::InvalidArgumentError(absl::StrCat(what, ": field \"light_dir\" is the zero vector"));
  }
  return a;
}

absl::StatusOr<TownSpec> LoadTownSpec(const std::string& name_or_path) {
  ASSIGN_OR_RETURN(const std::string path, ResolveSpecPath(name_or_path, "towns"));
  ASSIGN_OR_RETURN(const std::string text, ReadFile(path));
  return ParseTownSpec(text, path);
}

absl::StatusOr<Appearance> LoadAppearance(const std::string& name_or_path) {
  ASSIGN_OR_RETURN(const std::string path, ResolveSpecPath(name_or_path, "appearances"));
  ASSIGN_OR_RETURN(const std::string text, ReadFile(path));
  return ParseAppearance(text, path);
}

namespace {

// Offsets a polyline sideways (positive: to the right of travel).
std::vector<Vec2> OffsetRight(const std::vector<Vec2>& p, double d) {
  std::vector<Vec2> out(p.size());
  for (size_t i = 0; i < p.size(); ++i) {
    const Vec2 t = (p[std::min(i + 1, p.size() - 1)] - p[i == 0 ? 0 : i - 1]).Unit();
    out[i] = p[i] + t.Right() * d;
  }
  return out;
}

Lane MakeLane(std::vector<Vec2> points, int street, int from, int to) {
  Lane lane;
  lane.points = Resample(points, 1.0);
  lane.s = ArcLengths(lane.points);
  lane.street = street;
  lane.from_node = from;
  lane.to_node = to;
  return lane;
}

struct Street {
  int a = -1, b = -1;
  std::vector<Vec2> full;     // node to node
  std::vector<Vec2> trimmed;  // outside both intersections
  bool curved = false;
};

// The town's streets and how many meet at each intersection.
struct Grid {
  std::vector<Street> streets;
  std::vector<int> degree;  // per node
};

// Grid: the intersections (graph nodes) and the streets between grid
// neighbours, less the removed ones, bent where the spec curves them.
absl::StatusOr<Grid> LayStreets(const TownSpec& spec, double R, RoadGraph& g) {
  auto node_id = [&](int c, int r) { return r * spec.cols + c; };
  for (int r = 0; r < spec.rows; ++r) {
    for (int c = 0; c < spec.cols; ++c) g.nodes.push_back({c * spec.block, r * spec.block});
  }
  auto removed = [&](int c0, int r0, int c1, int r1) {
    for (const auto& e : spec.removed) {
      if ((e[0] == c0 && e[1] == r0 && e[2] == c1 && e[3] == r1) ||
          (e[0] == c1 && e[1] == r1 && e[2] == c0 && e[3] == r0)) {
        return true;
      }
    }
    return false;
  };
  auto bend_of = [&](int c0, int r0, int c1, int r1) {
    for (const auto& cs : spec.curved) {
      if (cs.from_col == c0 && cs.from_row == r0 && cs.to_col == c1 && cs.to_row == r1) return cs.bend;
      if (cs.from_col == c1 && cs.from_row == r1 && cs.to_col == c0 && cs.to_row == r0) return -cs.bend;
    }
    return 0.0;
  };
  Grid grid;
  grid.degree.assign(g.nodes.size(), 0);
  for (int r = 0; r < spec.rows; ++r) {
    for (int c = 0; c < spec.cols; ++c) {
      for (const auto& [dc, dr] : {std::pair<int, int>{1, 0}, {0, 1}}) {
        const int c1 = c + dc, r1 = r + dr;
        if (c1 >= spec.cols || r1 >= spec.rows || removed(c, r, c1, r1)) continue;
        Street st;
        st.a = node_id(c, r);
        st.b = node_id(c1, r1);
        const double bend = bend_of(c, r, c1, r1);
        st.curved = bend != 0;
        const Vec2 A = g.nodes[st.a], B = g.nodes[st.b];
        const Vec2 left = (B - A).Unit().Right() * -1.0;
        const int n = static_cast<int>(std::ceil((B - A).Norm() * 4));
        for (int i = 0; i <= n; ++i) {
          const double t = static_cast<double>(i) / n;
          // sin^2 keeps the street perpendicular to the intersections.
          const double bump = std::sin(M_PI * t) * std::sin(M_PI * t);
          st.full.push_back(A + (B - A) * t + left * (bend * bump));
        }
        for (const Vec2& p : st.full) {
          if ((p - A).Norm() >= R && (p - B).Norm() >= R) st.trimmed.push_back(p);
        }
        st.trimmed = Resample(st.trimmed, 1.0);
        ++grid.degree[st.a];
        ++grid.degree[st.b];
        grid.streets.push_back(std::move(st));
      }
    }
  }
  for (size_t v = 0; v < grid.degree.size(); ++v) {
    if (grid.degree[v] == 1) {
      return absl::InvalidArgumentError(absl::StrCat("town ", spec.name, ": intersection ", v,
                                                     " is a dead end (removed_streets)"));
    }
  }
  return grid;
}

// Street lanes: forward (a -> b) then backward, per street.
void AddStreetLanes(const Grid& grid, double half, RoadGraph& g) {
  for (size_t k = 0; k < grid.streets.size(); ++k) {
    const Street& st = grid.streets[k];
    g.lanes.push_back(MakeLane(OffsetRight(st.trimmed, half / 2), k, st.a, st.b));
    std::vector<Vec2> rev(st.trimmed.rbegin(), st.trimmed.rend());
    g.lanes.push_back(MakeLane(OffsetRight(rev, half / 2), k, st.b, st.a));
  }
}

// Traffic lights at intersections of three or more streets: the light of
// each node (-1: none).
std::vector<int> AddLights(const Grid& grid, Town& town) {
  std::vector<int> light_of_node(grid.degree.size(), -1);
  for (size_t v = 0; v < grid.degree.size(); ++v) {
    if (grid.degree[v] < 3) continue;
    light_of_node[v] = static_cast<int>(town.lights.size());
    TrafficLightLayout light;
    light.node = static_cast<int>(v);
    town.lights.push_back(light);
  }
  return light_of_node;
}

// Connectors: a quadratic Bezier from each street lane's end into every
// lane of another street leaving that intersection; lanes into a lit
// intersection join its light, grouped by direction.
void AddConnectors(const std::vector<int>& light_of_node, Town& town) {
  RoadGraph& g = town.graph;
  const int num_street_lanes = static_cast<int>(g.lanes.size());
  for (int i = 0; i < num_street_lanes; ++i) {
    const int v = g.lanes[i].to_node;
    for (int o = 0; o < num_street_lanes; ++o) {
      if (g.lanes[o].from_node != v || g.lanes[o].street == g.lanes[i].street) continue;
      const Lane& in = g.lanes[i];
      const Lane& out = g.lanes[o];
      const Vec2 p0 = in.points.back(), p2 = out.points.front();
      const Vec2 d0 = (in.points.back() - in.points[in.points.size() - 2]).Unit();
      const Vec2 d2 = (out.points[1] - out.points[0]).Unit();
      std::vector<Vec2> curve;
      const double cross = d0.Cross(d2);
      Vec2 ctrl = (p0 + p2) * 0.5;
      if (std::abs(cross) > 0.1) {
        const double t = (p2 - p0).Cross(d2) / cross;  // p0 + t d0 on the line through p2 along d2
        ctrl = p0 + d0 * t;
      }
      for (int k = 0; k <= 40; ++k) {
        const double t = k / 40.0;
        curve.push_back(p0 * ((1 - t) * (1 - t)) + ctrl * (2 * t * (1 - t)) + p2 * (t * t));
      }
      Lane conn = MakeLane(curve, -1, v, v);
      conn.next = {o};
      g.lanes[i].next.push_back(static_cast<int>(g.lanes.size()));
      g.lanes.push_back(std::move(conn));
    }
    if (light_of_node[v] >= 0) {
      Lane& in = g.lanes[i];
      const Vec2 d = (in.points.back() - in.points[in.points.size() - 2]).Unit();
      TrafficLightLayout& light = town.lights[light_of_node[v]];
      in.light = light_of_node[v];
      in.light_group = std::abs(d.x) >= std::abs(d.y) ? 0 : 1;
      light.lanes.push_back(i);
      light.groups.push_back(in.light_group);
    }
  }
}

struct Pose {
  double x = 0, y = 0, z = 0, yaw = 0;
};
struct Extent {
  double sx = 0, sy = 0, sz = 0;  // MuJoCo size
};

// One static geom of the town; the returned reference is valid until the next.
StaticGeom& AddGeom(Town& town, SegClass cls, const char* type, const char* material, const Pose& at,
                    const Extent& size, bool solid) {
  StaticGeom s;
  s.cls = cls;
  s.type = type;
  s.material = material;
  s.x = at.x; s.y = at.y; s.z = at.z; s.yaw = at.yaw;
  s.sx = size.sx; s.sy = size.sy; s.sz = size.sz;
  s.solid = solid;
  town.geoms.push_back(s);
  return town.geoms.back();
}

// Static geometry: intersection squares, then per street its asphalt in
// pieces (4 m on curves), edge and centre markings and sidewalks.
void AddRoadSurfaces(const Grid& grid, double half, double R, Town& town) {
  const RoadGraph& g = town.graph;
  const TownSpec& spec = town.spec;
  for (size_t v = 0; v < g.nodes.size(); ++v) {
    if (grid.degree[v] == 0) continue;
    AddGeom(town, kClassRoad, "box", "road", {g.nodes[v].x, g.nodes[v].y, 0.01, 0}, {R, R, 0.01}, false);
  }
  for (const Street& st : grid.streets) {
    const std::vector<double> s = ArcLengths(st.trimmed);
    const double total = s.back();
    const double piece = st.curved ? 4.0 : total;
    const int pieces = std::max(1, static_cast<int>(std::round(total / piece)));
    auto at = [&](double arc) {
      const size_t i = std::min<size_t>(std::upper_bound(s.begin(), s.end(), arc) - s.begin(), s.size() - 1);
      const size_t j = i == 0 ? 1 : i;
      const double t = std::clamp((arc - s[j - 1]) / std::max(1e-9, s[j] - s[j - 1]), 0.0, 1.0);
      return st.trimmed[j - 1] + (st.trimmed[j] - st.trimmed[j - 1]) * t;
    };
    for (int k = 0; k < pieces; ++k) {
      const Vec2 p0 = at(total * k / pieces), p1 = at(total * (k + 1) / pieces);
      const Vec2 mid = (p0 + p1) * 0.5, dir = (p1 - p0).Unit(), right = dir.Right();
      const double yaw = std::atan2(dir.y, dir.x);
      const double len = (p1 - p0).Norm() / 2 + (st.curved ? 0.3 : 0.0);
      AddGeom(town, kClassRoad, "box", "road", {mid.x, mid.y, 0.01, yaw}, {len, half, 0.01}, false);
      for (double side : {-1.0, 1.0}) {
        const Vec2 e = mid + right * (side * (half - 0.25));
        AddGeom(town, kClassMarking, "box", "mark", {e.x, e.y, 0.022, yaw}, {len, 0.08, 0.004}, false);
        if (side > 0) {  // the centre line between the two directions
          AddGeom(town, kClassMarking, "box", "mark", {mid.x, mid.y, 0.022, yaw}, {len, 0.08, 0.004}, false);
        }
        const Vec2 w = mid + right * (side * (half + spec.sidewalk_width / 2));
        AddGeom(town, kClassSidewalk, "box", "walk", {w.x, w.y, 0.075, yaw},
                {len + (st.curved ? 0.3 : 0.0), spec.sidewalk_width / 2, 0.075}, false);
      }
    }
  }
}

// Stop lines and light poles with one lamp per incoming lane.
void AddLightPoles(double half, Town& town) {
  const RoadGraph& g = town.graph;
  for (size_t li = 0; li < town.lights.size(); ++li) {
    const TrafficLightLayout& light = town.lights[li];
    for (size_t k = 0; k < light.lanes.size(); ++k) {
      const Lane& in = g.lanes[light.lanes[k]];
      const Vec2 end = in.points.back();
      const Vec2 dir = (end - in.points[in.points.size() - 2]).Unit();
      const double yaw = std::atan2(dir.y, dir.x);
      const Vec2 stop = end - dir * 0.4;
      AddGeom(town, kClassMarking, "box", "mark", {stop.x, stop.y, 0.022, yaw}, {0.25, half / 2 - 0.1, 0.004}, false);
      const Vec2 pole = end + dir.Right() * (half / 2 + 1.2);
      AddGeom(town, kClassTrafficLight, "cylinder", "pole", {pole.x, pole.y, 2.0, 0}, {0.12, 2.0, 0}, true);
      StaticGeom& lamp =
          AddGeom(town, kClassTrafficLight, "box", "", {pole.x, pole.y, 4.3, yaw}, {0.25, 0.25, 0.5}, false);
      lamp.name = absl::StrCat("light_lamp_", li, "_", k);
    }
  }
}

// Buildings, placed by rejection so that they never touch a street or an
// intersection. Draws from `rng` (then PlaceTrees does).
void PlaceBuildings(const Grid& grid, double half, double R, std::mt19937_64& rng, Town& town) {
  const RoadGraph& g = town.graph;
  const TownSpec& spec = town.spec;
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::vector<Vec2> street_points;
  for (const Street& st : grid.streets) {
    for (const Vec2& p : Resample(st.full, 1.0)) street_points.push_back(p);
  }
  const double lo_x = -spec.block * 0.5, hi_x = (spec.cols - 0.5) * spec.block;
  const double lo_y = -spec.block * 0.5, hi_y = (spec.rows - 0.5) * spec.block;
  struct Rect { double x0, y0, x1, y1; };
  std::vector<Rect> placed;
  auto clear_of_streets = [&](double cx, double cy, double hx, double hy, double clearance) {
    for (const Vec2& p : street_points) {
      if (std::abs(p.x - cx) < hx + clearance && std::abs(p.y - cy) < hy + clearance) return false;
    }
    for (size_t v = 0; v < g.nodes.size(); ++v) {
      if (grid.degree[v] == 0) continue;
      const double c = R + 1.0;
      if (std::abs(g.nodes[v].x - cx) < hx + c && std::abs(g.nodes[v].y - cy) < hy + c) return false;
    }
    return true;
  };
  const double clearance = half + spec.sidewalk_width + 1.0;
  for (int attempt = 0; attempt < spec.buildings * 40 && static_cast<int>(placed.size()) < spec.buildings;
       ++attempt) {
    const double hx = 0.5 * (spec.building_min_size + u01(rng) * (spec.building_max_size - spec.building_min_size));
    const double hy = 0.5 * (spec.building_min_size + u01(rng) * (spec.building_max_size - spec.building_min_size));
    const double h = spec.building_min_height + u01(rng) * (spec.building_max_height - spec.building_min_height);
    const double cx = lo_x + u01(rng) * (hi_x - lo_x), cy = lo_y + u01(rng) * (hi_y - lo_y);
    const int variant = static_cast<int>(rng() % 64);
    if (!clear_of_streets(cx, cy, hx, hy, clearance)) continue;
    bool overlaps = false;
    for (const Rect& r : placed) {
      if (cx - hx < r.x1 + 1 && cx + hx > r.x0 - 1 && cy - hy < r.y1 + 1 && cy + hy > r.y0 - 1) overlaps = true;
    }
    if (overlaps) continue;
    placed.push_back({cx - hx, cy - hy, cx + hx, cy + hy});
    AddGeom(town, kClassBuilding, "box", "building", {cx, cy, h / 2, 0}, {hx, hy, h / 2}, true).variant = variant;
  }
}

// Trees on the outer half of the sidewalks, away from light poles and other trees.
void PlaceTrees(const Grid& grid, double half, std::mt19937_64& rng, Town& town) {
  const TownSpec& spec = town.spec;
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int t = 0, attempt = 0; t < spec.trees && attempt < spec.trees * 20; ++attempt) {
    const Street& st = grid.streets[rng() % grid.streets.size()];
    const std::vector<double> s = ArcLengths(st.trimmed);
    const double a = 3.0 + u01(rng) * std::max(0.0, s.back() - 6.0);
    const double side = (rng() & 1) ? 1.0 : -1.0;
    size_t i = std::min<size_t>(std::upper_bound(s.begin(), s.end(), a) - s.begin(), s.size() - 1);
    if (i == 0) i = 1;
    const Vec2 dir = (st.trimmed[i] - st.trimmed[i - 1]).Unit();
    const Vec2 p = st.trimmed[i] + dir.Right() * (side * (half + spec.sidewalk_width * 0.7));
    bool near_other = false;
    for (const StaticGeom& o : town.geoms) {
      if ((o.cls == kClassTrafficLight || o.material == "trunk") && std::hypot(o.x - p.x, o.y - p.y) < 6) near_other = true;
    }
    if (near_other) continue;
    AddGeom(town, kClassOther, "cylinder", "trunk", {p.x, p.y, 1.5, 0}, {0.2, 1.5, 0}, true);
    AddGeom(town, kClassOther, "sphere", "crown", {p.x, p.y, 4.0, 0}, {1.7, 0, 0}, false);
    ++t;
  }
}

}  // namespace

absl::StatusOr<Town> BuildTown(const TownSpec& spec, uint64_t seed) {
  Town town;
  town.spec = spec;
  const double half = town.half_road(), R = town.intersection_half();
  ASSIGN_OR_RETURN(const Grid grid, LayStreets(spec, R, town.graph));
  AddStreetLanes(grid, half, town.graph);
  AddConnectors(AddLights(grid, town), town);
  AddRoadSurfaces(grid, half, R, town);
  AddLightPoles(half, town);
  // A named stream of the town seed (core/seeding.h), like every other stream.
  std::mt19937_64 rng(DeriveSeed(seed, "town.decoration"));
  PlaceBuildings(grid, half, R, rng, town);
  PlaceTrees(grid, half, rng, town);
  return town;
}

namespace {

// Flat decoration drawn as one mesh per material: llvmpipe pays per draw
// call, and there are hundreds of marking and sidewalk boxes.
bool Merged(const StaticGeom& g) {
  return !g.solid && g.type == "box" && g.name.empty() && (g.material == "mark" || g.material == "walk");
}

// Vertices and faces (4 unshared vertices per side, so normals stay flat).
std::string MergedMeshXml(const Town& town, const std::string& material) {
  std::string vertices, faces;
  int base = 0;
  static constexpr int kSides[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                       {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const StaticGeom& g : town.geoms) {
    if (!Merged(g) || g.material != material) continue;
    const double c = std::cos(g.yaw), sn = std::sin(g.yaw);
    double corner[8][3];
    for (int k = 0; k < 8; ++k) {
      const double lx = (k & 1 ? 1 : -1) * g.sx, ly = (k & 2 ? 1 : -1) * g.sy, lz = (k & 4 ? 1 : -1) * g.sz;
      corner[k][0] = g.x + c * lx - sn * ly;
      corner[k][1] = g.y + sn * lx + c * ly;
      corner[k][2] = g.z + lz;
    }
    for (const auto& side : kSides) {
      for (int k : side) absl::StrAppend(&vertices, absl::StrFormat("%.3f %.3f %.4f ", corner[k][0], corner[k][1], corner[k][2]));
      absl::StrAppend(&faces, base, " ", base + 1, " ", base + 2, " ", base, " ", base + 2, " ", base + 3, " ");
      base += 4;
    }
  }
  if (base == 0) return "";
  return absl::StrCat("<mesh name=\"merged_", material, "\" vertex=\"", vertices, "\" face=\"", faces, "\"/>\n");
}

// The MJCF name of each town.geoms entry drawn on its own ("" for merged ones).
std::vector<std::string> StaticGeomNames(const Town& town) {
  std::vector<std::string> names;
  std::map<SegClass, int> count;
  for (const StaticGeom& g : town.geoms) {
    names.push_back(Merged(g) ? "" : g.name.empty() ? absl::StrCat(ClassPrefix(g.cls), "_", count[g.cls]++) : g.name);
  }
  return names;
}

}  // namespace

std::string TownAssetsXml(const Town& town, const Appearance& a) {
  std::string x;
  absl::StrAppend(&x, "<texture name=\"sky\" type=\"skybox\" builtin=\"gradient\" rgb1=\"", Rgb(a.sky_top),
                  "\" rgb2=\"", Rgb(a.sky_horizon), "\" width=\"64\" height=\"64\"/>\n");
  // Noise textures are filled in after loading (FillProceduralTextures).
  absl::StrAppend(&x, "<texture name=\"asphalt\" type=\"2d\" builtin=\"flat\" rgb1=\"1 1 1\" width=\"64\" height=\"64\"/>\n");
  absl::StrAppend(&x, "<texture name=\"grass\" type=\"2d\" builtin=\"flat\" rgb1=\"1 1 1\" width=\"64\" height=\"64\"/>\n");
  absl::StrAppend(&x, "<texture name=\"facade\" type=\"2d\" builtin=\"checker\" rgb1=\"1 1 1\" rgb2=\".55 .6 .7\" width=\"32\" height=\"32\"/>\n");
  absl::StrAppend(&x, "<texture name=\"tiles\" type=\"2d\" builtin=\"checker\" rgb1=\"1 1 1\" rgb2=\".85 .85 .85\" width=\"32\" height=\"32\"/>\n");
  auto material = [&](const std::string& name, const std::string& tex, const char* rep,
                      const std::array<float, 3>& c, double emission) {
    absl::StrAppend(&x, "<material name=\"", name, "\"", tex.empty() ? "" : absl::StrCat(" texture=\"", tex, "\" texuniform=\"true\" texrepeat=\"", rep, "\""),
                    " rgba=\"", Rgb(c), " 1\" specular=\"0.1\" emission=\"", emission, "\"/>\n");
  };
  material("road", "asphalt", "0.25 0.25", a.road, 0);
  material("ground", "grass", "0.1 0.1", a.ground, 0);
  material("walk", "tiles", "0.6 0.6", a.sidewalk, 0);
  material("mark", "", "", a.marking, 0.3);
  material("trunk", "", "", a.trunk, 0);
  material("crown", "", "", a.crown, 0);
  material("pole", "", "", a.pole, 0);
  for (size_t i = 0; i < a.buildings.size(); ++i) {
    material(absl::StrCat("building", i), "facade", "0.25 0.25", a.buildings[i], 0);
  }
  for (size_t i = 0; i < a.vehicles.size(); ++i) {
    material(absl::StrCat("vehicle", i), "", "", a.vehicles[i], 0);
  }
  material("walk_flat", "", "", a.sidewalk, 0);
  for (const char* m : {"mark", "walk"}) absl::StrAppend(&x, MergedMeshXml(town, m));
  return x;
}

std::vector<std::string> TownSolidGeomNames(const Town& town) {
  const std::vector<std::string> names = StaticGeomNames(town);
  std::vector<std::string> solids;
  for (size_t i = 0; i < town.geoms.size(); ++i) {
    if (town.geoms[i].solid) solids.push_back(names[i]);
  }
  return solids;
}

std::string TownWorldXml(const Town& town, const Appearance& a) {
  std::string x;
  absl::StrAppend(&x, "<light name=\"sun\" directional=\"true\" castshadow=\"false\" pos=\"0 0 50\" dir=\"",
                  absl::StrFormat("%.3f %.3f %.3f", a.light_dir[0], a.light_dir[1], a.light_dir[2]),
                  "\" diffuse=\"", Rgb(a.light_diffuse), "\" ambient=\"", Rgb(a.light_ambient),
                  "\" specular=\"0.1 0.1 0.1\"/>\n");
  const double cx = (town.spec.cols - 1) * town.spec.block / 2, cy = (town.spec.rows - 1) * town.spec.block / 2;
  // Collisions are explicit pairs (world.cc): no geom here collides by type.
  absl::StrAppend(&x, "<geom name=\"", kGroundGeom, "\" type=\"plane\" pos=\"", cx, " ", cy, " 0\" size=\"",
                  town.spec.cols * town.spec.block * 2, " ", town.spec.rows * town.spec.block * 2,
                  " 40\" material=\"ground\" contype=\"0\" conaffinity=\"0\" group=\"1\" friction=\"1.0 0.005 0.0001\"/>\n");
  for (const char* m : {"mark", "walk"}) {
    if (MergedMeshXml(town, m).empty()) continue;
    absl::StrAppend(&x, "<geom name=\"", std::string(m) == "mark" ? "mark" : "walk", "_merged\" type=\"mesh\" mesh=\"merged_", m,
                    "\" material=\"", std::string(m) == "mark" ? "mark" : "walk_flat",
                    "\" contype=\"0\" conaffinity=\"0\" group=\"1\"/>\n");
  }
  const std::vector<std::string> names = StaticGeomNames(town);
  for (size_t i = 0; i < town.geoms.size(); ++i) {
    const StaticGeom& g = town.geoms[i];
    if (Merged(g)) continue;
    const std::string& name = names[i];
    std::string material = g.material;
    if (material == "building") material = absl::StrCat("building", g.variant % a.buildings.size());
    absl::StrAppend(&x, "<geom name=\"", name, "\" type=\"", g.type, "\" pos=\"",
                    absl::StrFormat("%.4f %.4f %.4f", g.x, g.y, g.z), "\" quat=\"",
                    absl::StrFormat("%.6f 0 0 %.6f", std::cos(g.yaw / 2), std::sin(g.yaw / 2)),
                    "\" size=\"", absl::StrFormat("%.4f %.4f %.4f", g.sx, g.sy, g.sz), "\"",
                    material.empty() ? " rgba=\"0.1 0.1 0.1 1\"" : absl::StrCat(" material=\"", material, "\""),
                    " contype=\"0\" conaffinity=\"0\" group=\"", g.solid ? 0 : 1, "\"",
                    "/>\n");
  }
  return x;
}

}  // namespace carnet::envs
