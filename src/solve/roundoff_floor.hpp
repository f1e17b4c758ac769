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

/// Per dof, on the same scale: the rounding of the gradient measured at `state`, the largest change
/// of ev's relative gradient under `shifts` rigid shifts of every sphere and wall by under half a
/// diameter each way along each axis. A scene periodic in x and y is exactly invariant under them,
/// so the changes are rounding alone: the coordinates round differently but keep their magnitude.
/// Sideways dofs measured up to 42 times the factor-1 estimate above on E_d/E_o = 1e4 sediments
/// (bench_gradient_noise). The rounding of orientations, which no shift changes, is sampled only
/// through its coupling, so this is a lower bound for rotations. Empty when the box is not periodic
/// sideways.
Eigen::VectorXd measured_gradient_noise(const State& state, const DofMap& dofs, const Evaluation& ev,
                                        const Enthalpy& enthalpy, int shifts);

}  // namespace oedo::detail
