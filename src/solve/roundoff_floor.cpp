// The round-off floor per dof (roundoff_floor.hpp).
#include "roundoff_floor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "oedo/solve/residual.hpp"

namespace oedo::detail {

namespace {

/// A dof's coordinate: the axis and |x| of a translation, z and |z| of a wall, or none (axis -1:
/// rotations and the box strain, whose lengths do not come from coordinates).
struct Coordinate {
  int axis = -1;
  double magnitude = 0.0;
};

std::vector<Coordinate> coordinates(const State& state, const DofMap& dofs) {
  std::vector<Coordinate> c(dofs.size);
  for (int i = 0; i < state.size(); ++i)
    for (int axis = 0; axis < 3; ++axis) c[dofs.translation[i] + axis] = {axis, std::abs(state.position[i][axis])};
  if (dofs.wall_bottom >= 0) c[dofs.wall_bottom] = {2, std::abs(state.walls.bottom)};
  if (dofs.wall_top >= 0) c[dofs.wall_top] = {2, std::abs(state.walls.top)};
  return c;
}

}  // namespace

Eigen::VectorXd roundoff_floor(const State& state, const DofMap& dofs, const Evaluation& ev, const Model& model,
                               double pressure, double floor_factor) {
  const int n = dofs.size;
  // Sphere of each translation and rotation dof, so that a coupling to any dof of a partner sphere
  // brings in the partner's coordinate along this dof's axis.
  std::vector<int> sphere(n, -1);
  for (int i = 0; i < state.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      sphere[dofs.translation[i] + k] = i;
      if (dofs.rotation[i] >= 0) sphere[dofs.rotation[i] + k] = i;
    }
  const std::vector<Coordinate> coordinate = coordinates(state, dofs);
  auto partner_magnitude = [&](int axis, int other) {
    if (sphere[other] >= 0) return std::abs(state.position[sphere[other]][axis]);
    return coordinate[other].axis == axis ? coordinate[other].magnitude : 0.0;
  };

  // Each term's force carries an error of about eps times its stiffness times the length its
  // geometry is computed from, and terms of either sign add their errors: so the sum over terms of
  // |H_dd|, not |sum H_dd| (which cancels where compressed and stretched springs meet).
  Eigen::VectorXd stiffness = Eigen::VectorXd::Zero(n);
  std::vector<double> reach(n, 0.0);  // the largest |x| along the dof's axis it is computed from
  for (int d = 0; d < n; ++d) reach[d] = coordinate[d].magnitude;
  for (const auto& t : ev.triplets) {
    const int r = static_cast<int>(t.row()), s = static_cast<int>(t.col());
    if (r == s) {
      stiffness[r] += std::abs(t.value());
    } else {  // the upper triangle only: the coupling counts for both dofs
      if (coordinate[r].axis >= 0) reach[r] = std::max(reach[r], partner_magnitude(coordinate[r].axis, s));
      if (coordinate[s].axis >= 0) reach[s] = std::max(reach[s], partner_magnitude(coordinate[s].axis, r));
    }
  }

  Eigen::VectorXd length(n);
  for (int d = 0; d < n; ++d) length[d] = coordinate[d].axis >= 0 ? 2.0 * model.a + reach[d] : 2.0;
  if (dofs.box_strain >= 0) length[dofs.box_strain] = 1.0;

  const ResidualScales scales = residual_scales(state, model, pressure);
  const Eigen::VectorXd inverse_scale = relative_gradient(Eigen::VectorXd::Ones(n), dofs, scales);
  return floor_factor * std::numeric_limits<double>::epsilon() *
         length.cwiseProduct(stiffness).cwiseProduct(inverse_scale);
}

Eigen::VectorXd measured_gradient_noise(const State& state, const DofMap& dofs, const Evaluation& ev,
                                        const Enthalpy& enthalpy, int shifts) {
  if (!(state.box.length.x() > 0.0 && state.box.length.y() > 0.0)) return {};
  const Model& model = enthalpy.model();
  const ResidualScales scales = residual_scales(state, model, enthalpy.pressure());
  const Eigen::VectorXd g = relative_gradient(ev.gradient, dofs, scales);
  Eigen::VectorXd noise = Eigen::VectorXd::Zero(dofs.size);
  State shifted = state;
  for (int s = 0; s < shifts; ++s) {
    // Irregular fractions in [-1/2, 1/2): golden, silver and plastic ratio sequences, no two
    // shifts alike. The walls move with the spheres: then z is shifted too, exactly invariant as well
    // (the load terms see only differences of heights, or forces that sum to zero).
    const double fx = std::fmod(0.3711 + 0.6180339887 * s, 1.0) - 0.5;
    const double fy = std::fmod(0.137 + 0.4142135624 * s, 1.0) - 0.5;
    const double fz = std::fmod(0.529 + 0.7548776662 * s, 1.0) - 0.5;
    const Eigen::Vector3d shift = 2.0 * model.a * Eigen::Vector3d(fx, fy, fz);
    for (int i = 0; i < state.size(); ++i) shifted.position[i] = state.position[i] + shift;
    shifted.walls.bottom = state.walls.bottom + shift.z();
    shifted.walls.top = state.walls.top + shift.z();
    const Evaluation e = enthalpy.evaluate(shifted, dofs, Need::gradient);
    if (!e.feasible) continue;  // a contact on the hard limit rounded past it: no gradient to compare
    noise = noise.cwiseMax((relative_gradient(e.gradient, dofs, scales) - g).cwiseAbs());
  }
  return noise;
}

}  // namespace oedo::detail
