#include "core/seeding.h"

namespace carnet {

uint64_t MixSeed(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

uint64_t DeriveSeed(uint64_t run_seed, std::string_view name) {
  uint64_t h = 0xcbf29ce484222325ULL;  // FNV-1a, 64 bit
  for (unsigned char c : name) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return MixSeed(run_seed ^ h);
}

uint64_t SeedTree::Seed(std::string_view name) {
  const uint64_t s = DeriveSeed(run_seed_, name);
  derived_[std::string(name)] = s;
  return s;
}

}  // namespace carnet
