#pragma once
// What double precision resolves of each force component: Newton's test for a stall that is
// round-off (newton.hpp). Its own file so that the estimate can be tested dof by dof.
#include <Eigen/Core>

#include "oedo/energy/dof_map.hpp"
#include "oedo/energy/enthalpy.hpp"
#include "oedo/model/model.hpp"
#include "oedo/model/state.hpp"

namespace oedo::detail {

/// Per dof, on the scale of relative_gradient (a fraction of the load pi a^2 P on one sphere):
/// floor_factor * eps * L_d * (sum over terms of |H_dd|). A force is computed from coordinate
/// differences, each rounded to eps times the larger coordinate, so L_d = 2a + the largest |x| in
/// d's direction among the sphere and every sphere or wall it interacts with (from ev's Hessian
/// pattern: a pair across the periodic boundary is computed from coordinates a box length apart);
/// 2 for rotations, 1 for the box strain. ev must hold the Hessian (Need::hessian).
Eigen::VectorXd roundoff_floor(const State& state, const DofMap& dofs, const Evaluation& ev, const Model& model,
                               double pressure, double floor_factor);

}  // namespace oedo::detail
