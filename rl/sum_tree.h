// A sum tree and a min tree over the same leaves: the data structure behind
// proportional prioritized replay (Schaul et al. 2016). Setting a leaf and
// finding the leaf at a prefix sum are O(log n). Every inner node is
// recomputed from its two children, so the tree is a pure function of its
// leaves: rebuilding from saved leaves gives the same sums bit for bit.
#ifndef CARNET_RL_SUM_TREE_H_
#define CARNET_RL_SUM_TREE_H_

#include <cstdint>
#include <vector>

namespace carnet::rl {

class SumTree {
 public:
  // Room for `capacity` (>= 1) leaves, all starting at priority 0.
  explicit SumTree(int64_t capacity);

  int64_t capacity() const { return capacity_; }

  // Sets leaf `index` in [0, capacity) to `priority` (finite, >= 0).
  void Set(int64_t index, double priority);
  double Get(int64_t index) const { return sum_[leaf_base_ + index]; }

  // Sum of all leaves.
  double Total() const { return sum_[1]; }
  // Smallest priority among the leaves ever Set (+inf when none was).
  double Min() const { return min_[1]; }

  // The leaf i with sum(0..i-1) <= mass < sum(0..i), for mass in
  // [0, Total()). Never returns a zero-priority leaf while Total() > 0: when
  // rounding would step into an empty subtree the walk stays on the other
  // side.
  int64_t FindPrefixSum(double mass) const;

  int64_t MemoryBytes() const { return static_cast<int64_t>((sum_.size() + min_.size()) * sizeof(double)); }

 private:
  int64_t capacity_;
  int64_t leaf_base_;        // power of two >= capacity; leaf i is node leaf_base_ + i
  std::vector<double> sum_;  // node 1 is the root; node k's children are 2k, 2k+1
  std::vector<double> min_;
};

}  // namespace carnet::rl

#endif  // CARNET_RL_SUM_TREE_H_
