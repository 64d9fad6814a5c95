// One uint64 seed per run; every random stream is derived from it by name,
// so adding a stream never shifts the others, and the derivation is the same
// on every machine.
#ifndef CARNET_CORE_SEEDING_H_
#define CARNET_CORE_SEEDING_H_

#include <cstdint>
#include <map>
#include <random>
#include <string>
#include <string_view>

namespace carnet {

// splitmix64 finaliser: a bijective 64-bit mixer.
uint64_t MixSeed(uint64_t x);

// The seed of stream `name` of a run: MixSeed(run_seed ^ FNV-1a(name)).
uint64_t DeriveSeed(uint64_t run_seed, std::string_view name);

// Named sub-streams of one run seed. Every stream handed out is remembered
// so the run can log all of them.
class SeedTree {
 public:
  explicit SeedTree(uint64_t run_seed) : run_seed_(run_seed) {}
  uint64_t run_seed() const { return run_seed_; }
  uint64_t Seed(std::string_view name);
  std::mt19937_64 Rng(std::string_view name) { return std::mt19937_64(Seed(name)); }
  // A child tree for a component, e.g. Child("repeat3").
  SeedTree Child(std::string_view name) { return SeedTree(Seed(name)); }
  const std::map<std::string, uint64_t>& derived() const { return derived_; }

 private:
  uint64_t run_seed_;
  std::map<std::string, uint64_t> derived_;
};

}  // namespace carnet

#endif  // CARNET_CORE_SEEDING_H_
