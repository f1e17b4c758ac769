#pragma once
// Aggregates by hierarchical reaction-limited cluster-cluster aggregation (paper Sec. II B):
// clusters of equal size are joined two at a time (1+1, 2+2, ...), every contact between them
// equally likely: random rotation, random sphere of each, random direction, overlaps rejected.
#include <Eigen/Core>
#include <vector>

#include "oedo/build/rng.hpp"

namespace oedo {

/// N_a sphere centres (diameter 1), connected by contacts at centre distance contact_distance
/// (2a + g_c), no two closer than 2a, centred on their centre of mass. When N_a is not a power of
/// two the cluster left over at a level waits for the next one (5 = ((1+1)+(1+1))+1). Throws
/// InputError naming initial.N_a or initial.g_c for impossible input.
std::vector<Eigen::Vector3d> rcca_aggregate(int N_a, double contact_distance, Rng& rng);

/// sqrt(mean |x_i - x_cm|^2) of the centres (point masses; a solid sphere of diameter 1 adds
/// 3/20 to R_g^2).
double radius_of_gyration(const std::vector<Eigen::Vector3d>& x);

}  // namespace oedo
