#include "envs/world.h"

#include <cstring>
#include <random>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/seeding.h"

namespace carnet::envs {

namespace {
constexpr double kExtent = 100;  // metres; MuJoCo's clip and fog distances are in these units
std::string Rgb(const std::array<float, 3>& c) { return absl::StrFormat("%.3f %.3f %.3f", c[0], c[1], c[2]); }
std::string TrafficChassisGeom(int i) { return absl::StrCat("veh_traffic_", i, "_chassis"); }

// Every contact the simulation has, as an explicit pair: the ego's wheels on
// the ground, its chassis against the town's solids and the traffic cars.
// Left to collide by type, MuJoCo tests each moving body against every one of
// the world body's geoms on every physics step: on town01 that was more than
// half the simulator's time without rendering (0.70 ms per control step,
// 0.32 ms now). The friction is what the geoms' own values combined to (condim
// 3), so the simulation is the same, bit for bit.
std::string ContactPairsXml(const Town& town, const WorldOptions& o) {
  std::string x;
  auto pair = [&x](const std::string& a, const std::string& b) {
    absl::StrAppend(&x, "<pair geom1=\"", a, "\" geom2=\"", b, "\" condim=\"3\" friction=\"1 1 0.005 0.0001 0.0001\"/>\n");
  };
  for (const std::string& wheel : EgoWheelGeomNames()) pair(kGroundGeom, wheel);
  for (const std::string& solid : TownSolidGeomNames(town)) pair(solid, kEgoChassisGeom);
  for (int i = 0; i < o.num_traffic; ++i) pair(kEgoChassisGeom, TrafficChassisGeom(i));
  return x;
}

}  // namespace

std::string WorldXml(const Town& town, const Appearance& a, const WorldOptions& o) {
  const double cx = (town.spec.cols - 1) * town.spec.block / 2, cy = (town.spec.rows - 1) * town.spec.block / 2;
  std::string x = absl::StrCat("<mujoco model=\"", town.spec.name, "_", a.name, "\">\n");
  absl::StrAppend(&x, "<compiler angle=\"radian\"/>\n");
  absl::StrAppend(&x, "<option timestep=\"", o.physics_dt, "\"/>\n");
  absl::StrAppend(&x, "<size njmax=\"300\" nconmax=\"100\"/>\n");
  absl::StrAppend(&x, "<statistic extent=\"", kExtent, "\" center=\"", cx, " ", cy, " 0\"/>\n");
  absl::StrAppend(&x, "<visual>\n<global offwidth=\"", o.image_width, "\" offheight=\"", o.image_height, "\"/>\n");
  // numquads 1: a box face is one quad, not MuJoCo's default 4x4. The light is
  // one directional sun with a faint specular term and the headlight has none,
  // so the finer grid moved pixels by at most 1-2 of 255 (snapshot frames of
  // both appearances), and llvmpipe paid a third more per frame for it.
  absl::StrAppend(&x, "<quality shadowsize=\"0\" offsamples=\"0\" numslices=\"12\" numstacks=\"8\" numquads=\"1\"/>\n");
  absl::StrAppend(&x, "<map znear=\"", 0.1 / kExtent, "\" zfar=\"", 500 / kExtent, "\" fogstart=\"",
                  a.haze_start / kExtent, "\" fogend=\"", a.haze_end / kExtent, "\"/>\n");
  absl::StrAppend(&x, "<rgba fog=\"", Rgb(a.haze_rgb), " 1\" haze=\"", Rgb(a.haze_rgb), " 1\"/>\n");
  absl::StrAppend(&x, "<headlight ambient=\"", Rgb(a.headlight_ambient), "\" diffuse=\"", Rgb(a.headlight_diffuse),
                  "\" specular=\"0 0 0\"/>\n</visual>\n");
  absl::StrAppend(&x, "<asset>\n", TownAssetsXml(town, a), "</asset>\n");
  absl::StrAppend(&x, "<worldbody>\n", TownWorldXml(town, a));
  absl::StrAppend(&x, EgoBodyXml(o.vehicle, "vehicle0"));
  for (int i = 0; i < o.num_traffic; ++i) {
    // Parked far away until the traffic model places them.
    const std::string material = absl::StrCat("vehicle", (i + 1) % a.vehicles.size());
    absl::StrAppend(&x, "<body name=\"traffic_", i, "\" mocap=\"true\" pos=\"", -1000 - 10 * i, " -1000 0\">",
                    "<geom name=\"", TrafficChassisGeom(i), "\" type=\"box\" size=\"2.2 0.9 0.45\" pos=\"0 0 0.7\""
                    " contype=\"0\" conaffinity=\"0\" group=\"2\" material=\"", material, "\"/>",
                    "<geom name=\"veh_traffic_", i, "_cabin\" type=\"box\" size=\"1.2 0.8 0.3\" pos=\"-0.3 0 1.4\""
                    " contype=\"0\" conaffinity=\"0\" group=\"2\" material=\"", material, "\"/></body>\n");
  }
  absl::StrAppend(&x, "</worldbody>\n<contact>\n", ContactPairsXml(town, o), "</contact>\n<actuator>\n", EgoActuatorXml(o.vehicle), "</actuator>\n");
  absl::StrAppend(&x, "<sensor>\n", EgoSensorXml(), "</sensor>\n</mujoco>\n");
  return x;
}

absl::StatusOr<mjModel*> CompileXml(const std::string& xml, const std::string& what) {
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const std::string name = "world.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), name.c_str(), static_cast<int>(xml.size())) != 0) {
    return absl::InternalError(absl::StrCat(what, ": could not create the in-memory MJCF file"));
  }
  std::memcpy(vfs->filedata[mj_findFileVFS(vfs.get(), name.c_str())], xml.data(), xml.size());
  char error[1000] = "";
  mjModel* m = mj_loadXML(name.c_str(), vfs.get(), error, sizeof(error));
  mj_deleteVFS(vfs.get());
  if (m == nullptr) return absl::InvalidArgumentError(absl::StrCat(what, ": MuJoCo rejected the MJCF: ", error));
  return m;
}

void FillProceduralTextures(mjModel* m, const Appearance& a) {
  std::mt19937_64 rng(DeriveSeed(0, a.name));
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const char* name : {"asphalt", "grass"}) {
    const int t = mj_name2id(m, mjOBJ_TEXTURE, name);
    if (t < 0) continue;
    const double amount = std::string(name) == "asphalt" ? a.road_noise : 0.25;
    unsigned char* rgb = m->tex_rgb + m->tex_adr[t];
    const int n = m->tex_width[t] * m->tex_height[t];
    for (int i = 0; i < n; ++i) {
      const int v = static_cast<int>(255 * (1 - amount * u(rng)));
      rgb[3 * i] = rgb[3 * i + 1] = rgb[3 * i + 2] = static_cast<unsigned char>(v);
    }
  }
}

absl::StatusOr<std::unique_ptr<World>> World::Create(Town town, Appearance appearance, const WorldOptions& options) {
  std::unique_ptr<World> w(new World());
  const std::string what = absl::StrCat("world ", town.spec.name, "/", appearance.name);
  auto model = CompileXml(WorldXml(town, appearance, options), what);
  if (!model.ok()) return model.status();
  w->m_ = *model;
  w->town_ = std::move(town);
  w->appearance_ = std::move(appearance);
  FillProceduralTextures(w->m_, w->appearance_);
  w->d_ = mj_makeData(w->m_);
  auto ego = EgoVehicle::Bind(w->m_, options.vehicle);
  if (!ego.ok()) return ego.status();
  w->ego_ = *ego;
  for (int i = 0; i < options.num_traffic; ++i) {
    const int body = mj_name2id(w->m_, mjOBJ_BODY, absl::StrCat("traffic_", i).c_str());
    w->traffic_mocap_.push_back(w->m_->body_mocapid[body]);
  }
  for (size_t li = 0; li < w->town_.lights.size(); ++li) {
    std::vector<int> lamps;
    for (size_t k = 0; k < w->town_.lights[li].lanes.size(); ++k) {
      const int g = mj_name2id(w->m_, mjOBJ_GEOM, absl::StrCat("light_lamp_", li, "_", k).c_str());
      if (g < 0) return absl::InternalError(absl::StrCat(what, ": lamp ", li, "_", k, " missing"));
      lamps.push_back(g);
    }
    w->lamp_geoms_.push_back(std::move(lamps));
  }
  w->geom_class_.resize(w->m_->ngeom);
  for (int g = 0; g < w->m_->ngeom; ++g) {
    const char* name = mj_id2name(w->m_, mjOBJ_GEOM, g);
    w->geom_class_[g] = name == nullptr ? kClassOther : ClassOfGeomName(name);
  }
  return w;
}

World::~World() {
  if (d_ != nullptr) mj_deleteData(d_);
  if (m_ != nullptr) mj_deleteModel(m_);
}

int World::ego_camera(const std::string& name) const {
  return mj_name2id(m_, mjOBJ_CAMERA, ("cam_" + name).c_str());
}

}  // namespace carnet::envs
