// Seeded shuffling that is bitwise the same on every platform: std::shuffle
// and std::uniform_int_distribution are implementation-defined, so this uses
// mt19937_64 (fully specified) with Lemire's multiply-shift bound.
#ifndef CARNET_DATA_PERMUTATION_H_
#define CARNET_DATA_PERMUTATION_H_

#include <cstdint>
#include <random>
#include <vector>

namespace carnet::data {

// Uniform in [0, n) for n > 0 (bias below 2^-40 for n < 2^24).
uint64_t UniformBelow(std::mt19937_64& rng, uint64_t n);

// A Fisher-Yates permutation of 0..n-1 from `seed`.
std::vector<int64_t> SeededPermutation(int64_t n, uint64_t seed);

}  // namespace carnet::data

#endif  // CARNET_DATA_PERMUTATION_H_
