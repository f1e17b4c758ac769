#pragma once
// The bonds grouped by the pair (i, j, image) they join, in the order the bond term sums them, laid
// out contiguously with their two pins' body-frame vectors: the ~50 bonds of a pair share one
// stencil, and reading each pin from the state's pin table (a sphere's 200 pins span 4.8 kB, a
// bond touches one of them on each side) stalled on a cache miss per pin once the table outgrew
// the caches. Kept across the evaluations of one minimization (the bonds change only between
// them), rebuilt whenever the bond list's version, the shared pins or N differ.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "oedo/model/state.hpp"

namespace oedo {

class BondGroups {
 public:
  struct Pair {
    int i, j;
    std::array<int, 3> image;
    int begin, end;  ///< this pair's range in pins()
  };
  struct Pins {
    Eigen::Vector3d u_i, u_j;  ///< body-frame unit vectors of the pin on i and of the pin on j
    int p, q;                  ///< their indices among the pins of i and of j
  };

  /// Groups the bonds of `state` (pairs ordered by i, then j, then first appearance; bonds within a
  /// pair in list order), unless they are those of the last call.
  void update(const State& state);

  const std::vector<Pair>& pairs() const { return pairs_; }
  const std::vector<Pins>& pins() const { return pins_; }
  int rebuilds() const { return rebuilds_; }

 private:
  std::uint64_t version_ = 0;
  std::shared_ptr<const std::vector<Eigen::Vector3d>> source_pins_;  ///< held, so its address stays unique
  int n_spheres_ = -1;
  std::vector<Pair> pairs_;
  std::vector<Pins> pins_;
  int rebuilds_ = 0;
};

}  // namespace oedo
