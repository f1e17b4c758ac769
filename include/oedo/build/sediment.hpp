#pragma once
// The initial sediment (paper Sec. II B): RCCA aggregates dropped one by one into a box periodic
// in x and y with its bottom at z = 0. Each gets a random orientation and lateral position above
// the deposit, loses leaf spheres until it no longer overlaps its own periodic image, and falls
// rigidly straight down until it first touches the deposit or the bottom. Never any overlap.
#include <Eigen/Core>
#include <vector>

#include "oedo/build/rng.hpp"

namespace oedo {

struct SedimentSpec {
  int N = 500;                    ///< spheres in the sediment; the last aggregate is cut to fit
  int aggregate_size = 16;        ///< N_a
  double contact_distance = 1.0;  ///< centre distance inside an aggregate, 2a + g_c
  double Lx = 11.0, Ly = 11.0;    ///< periodic lateral box
};

struct Sediment {
  std::vector<Eigen::Vector3d> position;  ///< x, y wrapped into [0, L); z >= a
  std::vector<int> aggregate;             ///< index of the aggregate each sphere came from
  int aggregates = 0;                     ///< aggregates deposited
  int trimmed = 0;                        ///< spheres removed for self-overlap across the box
  int cut = 0;                            ///< spheres removed from the last aggregate to reach N
};

/// Aggregate shapes come from `shapes`, orientation, placement and trimming from `deposition`,
/// so the two can be varied independently. Throws InputError naming system.N, box.Lx / box.Ly or
/// the initial.* fields for impossible input.
Sediment deposit_sediment(const SedimentSpec& spec, Rng& shapes, Rng& deposition);

/// Spheres of `x` overlapping another sphere of `x` through the lateral periodic images only
/// (minimum image distance < 2a), which an aggregate far narrower than the box never does.
std::vector<char> self_overlapping(const std::vector<Eigen::Vector3d>& x, double Lx, double Ly);

}  // namespace oedo
