#pragma once
// Residual forces of an enthalpy gradient, on the scales the stop rules and reports use.
#include <Eigen/Core>

#include "oedo/energy/dof_map.hpp"
#include "oedo/model/model.hpp"
#include "oedo/model/state.hpp"
#include "oedo/scene/scene.hpp"
#include "oedo/solve/summary.hpp"

namespace oedo {

struct ResidualScales {
  double sphere;  ///< pi a^2 P (falls back to k l_o at P = 0)
  double wall;    ///< P A
  double box;     ///< P V
  double lever;   ///< a: a torque M compares with forces as M / a
};

ResidualScales residual_scales(const State& state, const Model& model, double pressure);

/// gradient: dH over the dofs of `dofs` (forces are its negative).
Residual measure_residual(const Eigen::VectorXd& gradient, const DofMap& dofs, const ResidualScales& scales);

/// measure_residual(...).relative (norm = max) or .relative_rms alone, bit for bit: the largest
/// squared norms and one root each, not a root per sphere (what L-BFGS reads at every evaluation).
double relative_residual(const Eigen::VectorXd& gradient, const DofMap& dofs, const ResidualScales& scales,
                         ResidualNorm norm = ResidualNorm::max);

/// The size of r that a stop rule on `norm` reads: r.relative or r.relative_rms.
inline double relative_residual(const Residual& r, ResidualNorm norm) {
  return norm == ResidualNorm::rms ? r.relative_rms : r.relative;
}

/// The gradient divided component-wise by its dof's scale (torques by a as well): the vector whose
/// max norm is Residual::relative. Solvers use it for their stop rules.
Eigen::VectorXd relative_gradient(const Eigen::VectorXd& gradient, const DofMap& dofs,
                                  const ResidualScales& scales);

}  // namespace oedo
