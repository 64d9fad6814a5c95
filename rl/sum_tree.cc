#include "rl/sum_tree.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace carnet::rl {

SumTree::SumTree(int64_t capacity) : capacity_(std::max<int64_t>(capacity, 1)), leaf_base_(1) {
  while (leaf_base_ < capacity_) leaf_base_ *= 2;
  sum_.assign(2 * leaf_base_, 0.0);
  min_.assign(2 * leaf_base_, std::numeric_limits<double>::infinity());
}

void SumTree::Set(int64_t index, double priority) {
  assert(index >= 0 && index < capacity_);
  assert(std::isfinite(priority) && priority >= 0);
  int64_t node = leaf_base_ + index;
  sum_[node] = priority;
  min_[node] = priority;
  for (node /= 2; node >= 1; node /= 2) {
    sum_[node] = sum_[2 * node] + sum_[2 * node + 1];
    min_[node] = std::min(min_[2 * node], min_[2 * node + 1]);
  }
}

int64_t SumTree::FindPrefixSum(double mass) const {
  int64_t node = 1;
  while (node < leaf_base_) {
    const int64_t left = 2 * node;
    if (mass < sum_[left] || sum_[left + 1] <= 0.0) {
      node = left;
    } else {
      mass -= sum_[left];
      node = left + 1;
    }
  }
  return std::min(node - leaf_base_, capacity_ - 1);
}

}  // namespace carnet::rl
