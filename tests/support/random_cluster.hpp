#pragma once
// A small random configuration that exercises every energy term at once: overlapping spheres
// (soft region and hard-limit barrier), bonds between random pins, random orientations, a cluster
// straddling the periodic x and y faces, and spheres pressed into both piston walls.
#include <Eigen/Geometry>
#include <random>

#include "oedo/energy/terms.hpp"
#include "oedo/model/model.hpp"
#include "oedo/model/state.hpp"

namespace oedo::testing {

inline Eigen::Vector3d random_direction(std::mt19937_64& rng) {
  std::normal_distribution<double> gauss;
  Eigen::Vector3d v(gauss(rng), gauss(rng), gauss(rng));
  return v.normalized();
}

/// Overlaps are drawn in [min_overlap, max_overlap]; no other pair overlaps by more than that.
inline State random_cluster(std::uint64_t seed, const Model& model, int n = 6, double min_overlap = 0.004,
                            double max_overlap = 0.04) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  State s;
  s.box.length = Eigen::Vector3d(3.5, 3.5, 3.5);
  s.box.periodic_z = model.loading == LoadingModel::bulk;
  s.position.push_back(Eigen::Vector3d(0.05, 3.45, 1.5));
  while (s.size() < n) {
    const int parent = static_cast<int>(uni(rng) * s.size());
    const double delta = min_overlap + (max_overlap - min_overlap) * uni(rng);
    const Eigen::Vector3d x = s.position[parent] + (2 * model.a - delta) * random_direction(rng);
    bool ok = true;
    for (int i = 0; i < s.size() && ok; ++i) {
      if (i == parent) continue;
      const double d = 2 * model.a - s.box.minimum_image(x - s.position[i]).norm();
      ok = d < -min_overlap || (d > min_overlap && d < max_overlap);
    }
    if (ok) s.position.push_back(x);
  }
  s.pins_per_sphere = 4;
  std::vector<Eigen::Vector3d> pins;
  for (int i = 0; i < n; ++i) {
    s.orientation.push_back(Eigen::Quaterniond(Eigen::AngleAxisd(6.0 * uni(rng), random_direction(rng))));
    s.aggregate.push_back(0);
    for (int p = 0; p < s.pins_per_sphere; ++p) pins.push_back(random_direction(rng));
  }
  s.set_pins(std::move(pins));
  s.bonds = BondList(n, s.pins_per_sphere);
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      if (s.box.minimum_image(s.position[j] - s.position[i]).norm() < 2 * model.a)
        for (int p = 0; p < s.pins_per_sphere; ++p)
          if (s.bonds.pin_free(i, p) && s.bonds.pin_free(j, p) && uni(rng) < 0.5) s.bonds.add({i, p, j, p});
  double lo = s.position[0].z(), hi = lo;
  for (const auto& x : s.position) {
    lo = std::min(lo, x.z());
    hi = std::max(hi, x.z());
  }
  if (model.loading == LoadingModel::piston) {
    s.has_walls = true;
    s.walls = {lo - model.a + 0.5 * (min_overlap + max_overlap), hi + model.a - min_overlap - 0.25 * max_overlap};
  }
  if (model.loading == LoadingModel::slab) s.slab = slab_membership(s, model.a);
  return s;
}

}  // namespace oedo::testing
