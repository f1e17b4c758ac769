// Rigid frictionless walls of the piston model: each repels a sphere with the pair core law,
// applied to the overlap a - (distance from the centre to the wall).
#include <array>

#include "oedo/energy/compensated_sum.hpp"
#include "oedo/energy/core_law.hpp"
#include "oedo/energy/terms.hpp"

namespace oedo {

CoreResult add_wall_energy(const State& state, const DofMap& dofs, const Model& model, Assembly& out) {
  CoreResult result;
  if (!state.has_walls) return result;
  Eigen::Vector2d grad;
  Eigen::Matrix2d hess;
  CompensatedSum energy;
  for (int i = 0; i < state.size(); ++i) {
    const double z = state.position[i].z();
    // (overlap, its derivative by z_i, by the wall height, the wall's dof)
    const std::array<std::array<double, 3>, 2> sides{{{model.a - (z - state.walls.bottom), -1.0, 1.0},
                                                      {model.a - (state.walls.top - z), 1.0, -1.0}}};
    const std::array<int, 2> wall_dof{dofs.wall_bottom, dofs.wall_top};
    for (int side = 0; side < 2; ++side) {
      const double delta = sides[side][0];
      if (delta <= 0.0) continue;
      const ScalarLaw law = core_law(delta, model);
      energy.add(law.value);
      result.max_overlap = std::max(result.max_overlap, delta);
      ++result.contacts;
      if (out.need == Need::value) continue;
      const Eigen::Vector2d jac(sides[side][1], sides[side][2]);
      grad = law.d1 * jac;
      hess = law.d2 * jac * jac.transpose();
      out.scatter(std::array<int, 2>{dofs.translation[i] + 2, wall_dof[side]}, grad, hess);
    }
  }
  result.energy = energy.value();
  return result;
}

}  // namespace oedo
