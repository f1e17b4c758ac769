#pragma once
// One L-BFGS run of minimize_lbfgs (lbfgs.cpp): what the run's objective knows, and what can drive
// it: two libraries (lbfgs_libraries.cpp) and oedo's own driver (lbfgs_fused.cpp). A run starts at
// u = 0, the LbfgsObjective's reference, with a fresh memory. It ends on one of our stops (the
// residual test, the evaluation budget, a rescale or preconditioner refresh, an error) or on one
// of the driver's own.
#include <Eigen/Core>
#include <functional>
#include <string>

#include "oedo/solve/lbfgs.hpp"

namespace oedo::detail {

/// The "base" is the lowest point evaluated so far (where a line search starts from, to within
/// the library's acceptance rules); values are reported relative to the energy at the run's start.
struct LbfgsRun {
  LbfgsObjective* objective = nullptr;
  const LbfgsOptions* options = nullptr;
  int evaluations = 0;
  /// NLopt's maxeval is not a hard bound (its L-BFGS called the objective 3 times under maxeval
  /// 2): evaluate() refuses to evaluate past this and stops the run.
  int max_evaluations = 0;
  int lowered = 0;
  int infeasible = 0;
  int gradient_differences = 0;
  /// The run's scale was set by a contact deep in the barrier: once the lowest point's stiffest
  /// interaction has fallen below rescale_below, stop, so that the next run rescales from there.
  double rescale_below = 0.0, short_of_barrier = 0.0;
  bool rescale = false;
  /// LbfgsOptions::precondition_every: stop after this many lowerings (0 = never).
  int refresh_after = 0;
  bool refresh = false;
  /// At the enthalpy's round-off LBFGSpp's Armijo test fx <= f0 + step c g'd can pass at fx = f0:
  /// it went on for 200000 evaluations without a lowering (a 6-sphere cluster asked for 1e-14).
  /// The run stops after this many evaluations in a row with neither a lowering nor a new lowest
  /// residual.
  static constexpr int kStaleEvaluations = 100;
  int stale = 0;
  double lowest_residual = 0.0;
  bool went_stale = false;

  bool have_base = false;
  Eigen::VectorXd base_u, base_gradient;
  double base_value = 0.0, base_energy = 0.0, base_terms = 0.0;

  bool converged = false;
  Eigen::VectorXd converged_u;
  bool nonfinite = false;
  std::string error;
  /// Set by every stop of ours; the library adapter ends the run on it.
  bool stop_requested = false;

  /// The objective at u (n values) and, if grad is not null, its gradient. An infeasible point,
  /// and every point once a stop was requested, gets a value above any feasible one and a zero
  /// gradient. Never throws.
  double evaluate(unsigned n, const double* u, double* grad);
};

/// The stiffest interaction at the largest overlap max_overlap, given the stiffest one short of the
/// hard-limit barrier (lbfgs_stiffness at overlap 0).
double lbfgs_stiffness_at(double short_of_barrier, double max_overlap, const Model& model);

/// How a run ended: the library's code or message (or "stop" for ours), and whether it means the
/// library cannot run at all (invalid arguments, out of memory) rather than a stop to restart from.
struct LbfgsRunEnd {
  std::string code;
  bool fatal = false;
};

/// NLopt's NLOPT_LD_LBFGS (Luksan's PLIS) with `memory` correction pairs.
LbfgsRunEnd run_with_nlopt(LbfgsRun& run, int n, int memory);
/// LBFGSpp's L-BFGS with `memory` correction pairs and its backtracking line search to the Wolfe
/// conditions.
LbfgsRunEnd run_with_lbfgspp(LbfgsRun& run, int n, int memory);
/// LBFGSpp's algorithm as run_with_lbfgspp runs it, on oedo's own fused vector passes
/// (lbfgs_fused.cpp).
LbfgsRunEnd run_fused(LbfgsRun& run, int n, int memory);

/// What run_fused drives, for tests that script an objective: f(x) with its gradient written to
/// g (both n-vectors), and whether the run must end (asked after every evaluation).
struct FusedObjective {
  std::function<double(const Eigen::VectorXd& x, Eigen::VectorXd& g)> evaluate;
  std::function<bool()> stopped;
};
LbfgsRunEnd run_fused(const FusedObjective& objective, int n, int memory);

}  // namespace oedo::detail
