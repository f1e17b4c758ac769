#pragma once
// What a minimization reports: a termination reason nobody can mistake for convergence, the
// residual forces reached, and (Newton) whether the Hessian certified a local minimum.
#include <string>

namespace oedo {

enum class Termination {
  converged,       ///< residual below the requested tolerance
  max_iterations,  ///< iteration cap reached first
  stalled,         ///< no further decrease possible at this precision (round-off, line search)
  failure,         ///< numerical failure (factorization, non-finite values)
};

const char* to_string(Termination t);

/// Residual forces at a configuration. Forces relative to pi a^2 P (the load on one sphere),
/// torques as |M| / a on the same scale; wall and box imbalances relative to P A and P V.
struct Residual {
  double force_max = 0.0, force_rms = 0.0;    ///< |F_i| over spheres [simulation units]
  double torque_max = 0.0, torque_rms = 0.0;  ///< |M_i| over rotating spheres
  double wall_max = 0.0;                      ///< |net force| on a piston wall
  double box = 0.0;                           ///< |dH/d eps| of the box strain
  double relative = 0.0;  ///< max of the above, each divided by its load scale
  /// As relative, with the spheres' root mean squares in place of their largest force and torque
  /// (the walls and the box still by their largest): the 2-norm of the forces is sqrt(N) times it.
  double relative_rms = 0.0;
  /// Newton, after its trust region collapsed: the largest relative residual that double precision
  /// resolves at this state (the largest dof's floor, see newton.hpp); 0 when not measured.
  double floor = 0.0;
  /// The largest ratio over dofs of a residual to (tolerance + that dof's own floor): <= 1 means
  /// converged as far as double precision allows. 0 when not measured.
  double floor_ratio = 0.0;
};

struct MinimizeSummary {
  Termination termination = Termination::failure;
  std::string message;
  int iterations = 0;
  int evaluations = 0;
  double enthalpy = 0.0;
  Residual residual;
  bool certified = false;   ///< Newton: H (zero modes aside) positive definite at the end
  int negative_modes = -1;  ///< Newton: negative eigenvalues of the final Hessian, -1 unknown
  int zero_modes = -1;      ///< Newton: zero modes found and handled (pinned + near-zero), -1 not counted
  double seconds = 0.0;     ///< CPU seconds
};

}  // namespace oedo
