// Fuzz target: the town and appearance spec readers (envs/town.h) and what an
// accepted spec goes on to: the town layout (BuildTown) and the compiled
// MuJoCo world (World::Create). Input members: "town.json",
// "appearance.json". Seeds: the committed towns and appearances.
#include <algorithm>
#include <filesystem>

#include "absl/strings/str_cat.h"
#include "core/atomic_file.h"
#include "core/fuzz_target.h"
#include "envs/town.h"
#include "envs/world.h"

namespace carnet::envs {
namespace {

absl::Status Run(const fuzz::Bundle& input, const std::string&) {
  auto member = [&](const char* name) { return input.count(name) ? input.at(name) : std::string(); };
  absl::StatusOr<TownSpec> spec = ParseTownSpec(member("town.json"), "town.json");
  if (!spec.ok()) return spec.status();
  absl::StatusOr<Appearance> appearance = ParseAppearance(member("appearance.json"), "appearance.json");
  if (!appearance.ok()) return appearance.status();
  absl::StatusOr<Town> town = BuildTown(*spec, 1);
  if (!town.ok()) return town.status();
  absl::StatusOr<std::unique_ptr<World>> world = World::Create(*std::move(town), *appearance, WorldOptions());
  return world.status();
}

absl::StatusOr<std::vector<fuzz::Bundle>> Seeds(const std::string&) {
  std::vector<std::string> towns, appearances;
  for (const auto& [dir, list] : {std::pair{"envs/towns", &towns}, {"envs/appearances", &appearances}}) {
    for (const auto& entry : std::filesystem::directory_iterator(dir)) list->push_back(entry.path().string());
    std::sort(list->begin(), list->end());
  }
  std::vector<fuzz::Bundle> seeds;
  for (size_t i = 0; i < std::max(towns.size(), appearances.size()); ++i) {
    absl::StatusOr<std::string> town = ReadFile(towns[i % towns.size()]);
    absl::StatusOr<std::string> appearance = ReadFile(appearances[i % appearances.size()]);
    if (!town.ok()) return town.status();
    if (!appearance.ok()) return appearance.status();
    seeds.push_back({{"town.json", *town}, {"appearance.json", *appearance}});
  }
  return seeds;
}

}  // namespace
}  // namespace carnet::envs

carnet::fuzz::Target MakeTarget() { return {carnet::envs::Run, carnet::envs::Seeds}; }

CARNET_FUZZ_TARGET(MakeTarget)
