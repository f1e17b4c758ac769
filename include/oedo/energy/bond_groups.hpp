#pragma once
// The bonds grouped by the pair (i, j, image) they join, in the order the bond term sums them, laid
// out contiguously: the ~50 bonds of a pair share one stencil, and reading them through an index
// permutation of the bond list cost a cache miss per bond. Kept across the evaluations of one
// minimization (the bonds change only between them), rebuilt whenever the bond list differs.
#include <array>
#include <vector>

#include "oedo/model/bonds.hpp"

namespace oedo {

class BondGroups {
 public:
  struct Pair {
    int i, j;
    std::array<int, 3> image;
    int begin, end;  ///< this pair's range in pins()
  };
  struct Pins {
    int p, q;  ///< pin on i, pin on j
  };

  /// Groups `bonds` (pairs ordered by i, then j, then first appearance; bonds within a pair in
  /// list order), unless they equal the bonds of the last call.
  void update(const std::vector<Bond>& bonds, int n_spheres);

  const std::vector<Pair>& pairs() const { return pairs_; }
  const std::vector<Pins>& pins() const { return pins_; }
  int rebuilds() const { return rebuilds_; }

 private:
  std::vector<Bond> source_;
  int n_spheres_ = -1;
  std::vector<Pair> pairs_;
  std::vector<Pins> pins_;
  int rebuilds_ = 0;
};

}  // namespace oedo
