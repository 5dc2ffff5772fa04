// UnionFind: disjoint sets over the indices 0..n-1, with path halving. Each set's representative
// is its lowest index, so results do not depend on the order of the unions.
//
// Thread-safety: a value type; one thread at a time (Find compresses paths, so it writes).
#pragma once

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <vector>

namespace fdm {

class UnionFind {
 public:
  explicit UnionFind(size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0u); }

  size_t size() const { return parent_.size(); }

  // The representative (lowest index) of the set holding `a`. REQUIRES: a < size().
  uint32_t Find(uint32_t a) {
    while (parent_[a] != a) a = parent_[a] = parent_[parent_[a]];
    return a;
  }

  // Joins the sets of `a` and `b`. REQUIRES: both < size().
  void Union(uint32_t a, uint32_t b) {
    a = Find(a);
    b = Find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
  }

  // For every index, its set's representative; the structure is spent afterwards.
  std::vector<uint32_t> Representatives() && {
    for (uint32_t v = 0; v < parent_.size(); ++v) parent_[v] = Find(v);
    return std::move(parent_);
  }

 private:
  std::vector<uint32_t> parent_;
};

}  // namespace fdm
