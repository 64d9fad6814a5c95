// The compiled MuJoCo world of one town under one appearance: the static
// town, the ego car and the traffic cars (mocap bodies), with the lookups
// the simulator needs (geom -> segmentation class, lamp geoms, mocap ids).
#ifndef CARNET_ENVS_WORLD_H_
#define CARNET_ENVS_WORLD_H_

#include <memory>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>

#include "absl/status/statusor.h"
#include "envs/town.h"
#include "envs/vehicle.h"

namespace carnet::envs {

struct WorldOptions {
  int num_traffic = 8;
  int image_width = 256, image_height = 256;  // offscreen buffer size
  double physics_dt = 0.01;
  VehicleParams vehicle;
};

// The full MJCF text of the world.
std::string WorldXml(const Town& town, const Appearance& appearance, const WorldOptions& options);

// Compiles MJCF text held in memory (through a MuJoCo VFS).
absl::StatusOr<mjModel*> CompileXml(const std::string& xml, const std::string& what);

class World {
 public:
  static absl::StatusOr<std::unique_ptr<World>> Create(Town town, Appearance appearance,
                                                       const WorldOptions& options);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  mjModel* model() const { return m_; }
  mjData* data() const { return d_; }
  const Town& town() const { return town_; }
  const Appearance& appearance() const { return appearance_; }
  const EgoVehicle& ego() const { return ego_; }
  // Mocap index of traffic car i.
  const std::vector<int>& traffic_mocap() const { return traffic_mocap_; }
  // lamp_geoms()[light][k]: the lamp facing lane town().lights[light].lanes[k].
  const std::vector<std::vector<int>>& lamp_geoms() const { return lamp_geoms_; }
  // Segmentation class of every geom id.
  const std::vector<uint8_t>& geom_class() const { return geom_class_; }
  int ego_camera(const std::string& name) const;  // "front", "left", "right", "rear"

 private:
  World() = default;
  Town town_;
  Appearance appearance_;
  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
  EgoVehicle ego_;
  std::vector<int> traffic_mocap_;
  std::vector<std::vector<int>> lamp_geoms_;
  std::vector<uint8_t> geom_class_;
};

// Fills the procedural noise textures (asphalt, grass) from the appearance:
// deterministic, seeded by the appearance name.
void FillProceduralTextures(mjModel* m, const Appearance& appearance);

}  // namespace carnet::envs

#endif  // CARNET_ENVS_WORLD_H_
