#pragma once
// A structureless start (initial.kind = random): N spheres placed uniformly at random without
// overlap by random sequential addition, in the fully periodic box of the bulk model or in a
// column [0, Lz] with hard ends otherwise. RSA jams near phi = 0.38.
#include <Eigen/Core>
#include <vector>

#include "oedo/build/rng.hpp"
#include "oedo/model/box.hpp"

namespace oedo {

/// Height that holds N spheres at volume fraction phi over Lx x Ly: N (pi/6) / (Lx Ly phi).
double height_for_volume_fraction(int N, double Lx, double Ly, double phi);

/// Trials allowed for N spheres.
long long random_packing_trial_budget(int N);

/// N non-overlapping centres in box.length (periodic along box.periodic(axis); along a
/// non-periodic z the centres stay in [a, Lz - a]). Throws InputError naming initial.phi when the
/// trial budget runs out.
std::vector<Eigen::Vector3d> random_packing(int N, const PeriodicBox& box, Rng& rng);

}  // namespace oedo
