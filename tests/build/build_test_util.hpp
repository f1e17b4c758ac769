#pragma once
// Brute-force checks shared by the builder tests: O(N^2) on purpose, independent of the grids
// the builders use.
#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "oedo/model/box.hpp"

namespace oedo::testing {

/// Smallest minimum-image centre distance over all pairs (infinity for fewer than 2 spheres).
inline double min_pair_distance(const std::vector<Eigen::Vector3d>& x, const PeriodicBox& box) {
  double best = INFINITY;
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::size_t j = i + 1; j < x.size(); ++j) best = std::min(best, box.minimum_image(x[j] - x[i]).norm());
  return best;
}

/// Whether the spheres `members` are connected by contacts (distance <= reach, minimum image).
inline bool connected(const std::vector<Eigen::Vector3d>& x, const std::vector<int>& members, const PeriodicBox& box,
                      double reach) {
  if (members.empty()) return true;
  std::vector<char> seen(members.size(), 0);
  std::vector<std::size_t> stack{0};
  seen[0] = 1;
  std::size_t reached = 1;
  while (!stack.empty()) {
    const std::size_t v = stack.back();
    stack.pop_back();
    for (std::size_t w = 0; w < members.size(); ++w)
      if (!seen[w] && box.minimum_image(x[members[w]] - x[members[v]]).norm() <= reach) {
        seen[w] = 1;
        ++reached;
        stack.push_back(w);
      }
  }
  return reached == members.size();
}

inline PeriodicBox lateral_box(double Lx, double Ly) {
  PeriodicBox b;
  b.length = {Lx, Ly, 0.0};
  b.periodic_z = false;
  return b;
}

}  // namespace oedo::testing
