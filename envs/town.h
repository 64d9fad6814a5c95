// A town generated from a seed and a town spec (layout), rendered through an
// appearance spec (colours, textures, lighting, haze, camera noise). The two
// are independent: the same layout under a second appearance is the shifted
// domain for sim-to-real experiments.
#ifndef CARNET_ENVS_TOWN_H_
#define CARNET_ENVS_TOWN_H_

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "envs/road_graph.h"

namespace carnet::envs {

// Semantic classes (CONTRACTS.md); geoms are named "<prefix>_..." by class.
enum SegClass : uint8_t {
  kClassOther = 0,
  kClassRoad = 1,
  kClassMarking = 2,
  kClassSidewalk = 3,
  kClassBuilding = 4,
  kClassVehicle = 5,
  kClassPedestrian = 6,
  kClassTrafficLight = 7,
};
// The geom-name prefix of a class ("road", "mark", "walk", "bldg", "veh",
// "ped", "light"; anything else is "other").
const char* ClassPrefix(SegClass c);
SegClass ClassOfGeomName(const std::string& name);

struct CurvedStreet {
  int from_col = 0, from_row = 0, to_col = 0, to_row = 0;
  double bend = 0;  // metres the middle of the street is pushed sideways
};

struct TownSpec {
  std::string name;
  int cols = 4, rows = 4;        // intersections on the grid
  double block = 60;             // metres between neighbouring intersections
  double lane_width = 3.5;
  double sidewalk_width = 2.5;
  double intersection_margin = 4;  // intersection half-size beyond the road edge
  std::vector<CurvedStreet> curved;
  std::vector<std::array<int, 4>> removed;  // streets {c0,r0,c1,r1} left out of the grid
  int buildings = 60;
  double building_min_size = 8, building_max_size = 18;
  double building_min_height = 6, building_max_height = 30;
  int trees = 40;
  int traffic_vehicles = 8;
  double speed_limit_kmh = 30;
  double light_green_s = 10, light_yellow_s = 2, light_all_red_s = 2;
};

struct Appearance {
  std::string name;
  std::array<float, 3> sky_top{}, sky_horizon{}, ground{}, road{}, marking{}, sidewalk{},
      trunk{}, crown{}, pole{};
  std::vector<std::array<float, 3>> buildings, vehicles;
  double road_noise = 0.1;     // relative brightness noise of the asphalt texture
  std::array<float, 3> light_dir{}, light_diffuse{}, light_ambient{}, headlight_diffuse{},
      headlight_ambient{};
  double haze_start = 60, haze_end = 250;  // metres (MuJoCo fog)
  std::array<float, 3> haze_rgb{};
  double camera_noise_std = 0;  // grey levels, Gaussian, per pixel and channel
  double blur_sigma = 0;        // pixels at 256x256, scaled with the image size
};

absl::StatusOr<TownSpec> ParseTownSpec(const std::string& json_text, const std::string& what);
// The ranges ParseTownSpec enforces (sizes, counts, grid indices), each
// error naming `what` and the field.
absl::Status ValidateTownSpec(const TownSpec& spec, const std::string& what);
absl::StatusOr<Appearance> ParseAppearance(const std::string& json_text, const std::string& what);
// `name_or_path`: "town01" reads envs/towns/town01.json (core/user_path.h
// FromRunfiles: the working directory, else the binary's runfiles);
// anything containing '/' or ending in .json is a path.
absl::StatusOr<TownSpec> LoadTownSpec(const std::string& name_or_path);
absl::StatusOr<Appearance> LoadAppearance(const std::string& name_or_path);

// One static box/cylinder/sphere of the layout.
struct StaticGeom {
  SegClass cls = kClassOther;
  std::string type = "box";  // MuJoCo geom type
  std::string material;      // appearance material ("road", "building3", ...)
  double x = 0, y = 0, z = 0, yaw = 0;
  double sx = 0, sy = 0, sz = 0;  // MuJoCo size (half-extents for boxes)
  bool solid = false;             // the ego collides with it
  int variant = 0;                // palette slot (buildings)
  std::string name;               // empty: "<class prefix>_<n>"
};

// A traffic light at an intersection: lamps facing each incoming street
// lane, in two phase groups (the two crossing directions).
struct TrafficLightLayout {
  int node = -1;
  std::vector<int> lanes;  // incoming street lanes
  std::vector<int> groups; // phase group of each
};

struct Town {
  TownSpec spec;
  RoadGraph graph;
  std::vector<StaticGeom> geoms;
  std::vector<TrafficLightLayout> lights;
  double half_road() const { return spec.lane_width; }
  double intersection_half() const { return spec.lane_width + spec.intersection_margin; }
};

// The layout: streets, lanes, markings, sidewalks, buildings, trees, lights.
absl::StatusOr<Town> BuildTown(const TownSpec& spec, uint64_t seed);

// MJCF fragments for the town under an appearance: the <asset> children and
// the static <worldbody> children (lamp geoms are named
// "light_lamp_<light>_<lane index in that light>").
std::string TownAssetsXml(const Town& town, const Appearance& appearance);
std::string TownWorldXml(const Town& town, const Appearance& appearance);
// The names of the geoms the ego collides with (StaticGeom::solid), and of the
// ground plane its wheels roll on: the world declares those contacts as
// explicit pairs, and no town geom collides otherwise.
std::vector<std::string> TownSolidGeomNames(const Town& town);
inline constexpr const char* kGroundGeom = "other_ground";

}  // namespace carnet::envs

#endif  // CARNET_ENVS_TOWN_H_
