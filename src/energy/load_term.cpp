// The work of the applied pressure (paper Sec. II E and MODEL.md "Loading").
#include <array>
#include <cmath>
#include <numbers>

#include "oedo/energy/terms.hpp"

namespace oedo {

SlabMembership slab_membership(const State& state, double a) {
  SlabMembership slab(state.size(), 0);
  if (state.size() == 0) return slab;
  double lo = state.position[0].z(), hi = lo;
  for (const auto& x : state.position) {
    lo = std::min(lo, x.z());
    hi = std::max(hi, x.z());
  }
  // Column [z_b, z_t] = [lo - a, hi + a]; a sphere intersects the bottom slab [z_b, z_b + a]
  // when z - a < z_b + a.
  for (int i = 0; i < state.size(); ++i) {
    if (state.position[i].z() < lo + a) slab[i] |= kSlabBottom;
    if (state.position[i].z() > hi - a) slab[i] |= kSlabTop;
  }
  return slab;
}

double add_load_energy(const State& state, const DofMap& dofs, const Model& model, double pressure,
                       Assembly& out) {
  switch (model.loading) {
    case LoadingModel::piston: {
      const double force = pressure * state.box.area();
      if (out.need != Need::value)
        out.scatter(std::array<int, 2>{dofs.wall_bottom, dofs.wall_top}, Eigen::Vector2d(-force, force),
                    Eigen::Matrix2d::Zero());
      return force * state.walls.height();
    }
    case LoadingModel::bulk: {
      const double volume = state.box.length.prod();
      const double power = dofs.box_mode == BoxMode::iso ? 3.0 : 1.0;  // V = V0 e^{power eps}
      if (out.need != Need::value && dofs.box_strain >= 0)
        out.scatter(std::array<int, 1>{dofs.box_strain}, Eigen::Matrix<double, 1, 1>(power * pressure * volume),
                    Eigen::Matrix<double, 1, 1>(power * power * pressure * volume));
      return pressure * volume;
    }
    case LoadingModel::slab: {
      const double force = pressure * std::numbers::pi * model.a * model.a;
      const int n = state.size();
      double net = 0.0;
      std::vector<double> weight(n, 0.0);
      for (int i = 0; i < n; ++i) {
        const signed char m = i < static_cast<int>(state.slab.size()) ? state.slab[i] : 0;
        weight[i] = ((m & kSlabBottom) ? 1.0 : 0.0) - ((m & kSlabTop) ? 1.0 : 0.0);
        net += weight[i];
      }
      // Fixing the centre-of-mass height adds a multiplier force -net/n to every sphere, which
      // makes the linear potential's net force zero.
      const double mean = n > 0 ? net / n : 0.0;
      double energy = 0.0;
      for (int i = 0; i < n; ++i) {
        const double f = force * (weight[i] - mean);
        energy -= f * state.position[i].z();
        if (out.need != Need::value)
          out.scatter(std::array<int, 1>{dofs.translation[i] + 2}, Eigen::Matrix<double, 1, 1>(-f),
                      Eigen::Matrix<double, 1, 1>::Zero());
      }
      return energy;
    }
  }
  return 0.0;
}

}  // namespace oedo
