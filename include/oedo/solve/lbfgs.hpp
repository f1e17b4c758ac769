#pragma once
// L-BFGS minimization of the enthalpy at fixed bond topology and slab membership, through oedo's
// own driver (LBFGSpp's algorithm), LBFGSpp or NLopt (NLOPT_LD_LBFGS). Converged means
// Residual::relative (or relative_rms) <= tolerance at the returned state; any other stop is reported as
// max_iterations, stalled (naming the driver's last code) or failure. The state handed back is
// always feasible (no overlap past the hard limit).
#include <Eigen/Core>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "oedo/energy/dof_map.hpp"
#include "oedo/energy/enthalpy.hpp"
#include "oedo/model/state.hpp"
#include "oedo/solve/residual.hpp"
#include "oedo/solve/summary.hpp"

namespace oedo {

namespace detail {
class HessianPreconditioner;
}

struct LbfgsOptions {
  /// Stop as soon as an evaluated, feasible configuration has Residual::relative <= tolerance
  /// (norm = max) or Residual::relative_rms <= tolerance (norm = rms).
  double tolerance = 1e-10;
  ResidualNorm norm = ResidualNorm::max;
  /// Enthalpy evaluations, summed over all runs (each run also evaluates its start once, and
  /// the returned state is evaluated once more for the report).
  int max_evaluations = 200000;
  /// Correction pairs kept by L-BFGS (NLopt's own default, were it not set, grows as 1.3e6 / n and
  /// would allocate and use tens of thousands of pairs on small systems).
  int memory = 10;
  /// What drives each run. On 4000 frictionless spheres near jamming LBFGSpp's own work was 31 %
  /// of an L-BFGS run (session 24), NLopt's scalar loops 44 % (session 22); oedo's own driver, the
  /// same algorithm as LBFGSpp's, makes an evaluation there 1.12x cheaper (bench/README.md, session 24).
  LbfgsLibrary library = LbfgsLibrary::oedo;
  /// Runs after the first, each from the lowest-enthalpy state so far with a fresh memory, when
  /// the library stops on its own criteria (line-search failure, NLopt's fixed absolute gradient
  /// test) while the residual is still above tolerance. Exhausting them ends the solve as stalled. Runs
  /// stopped by us to rescale or to refresh the preconditioner do not count.
  int max_restarts = 30;
  /// Consecutive runs that do not lower the enthalpy at all, or that stop on LbfgsRun's rule for
  /// runs gone stale (kStaleEvaluations), after which the solve is reported stalled. Each such run
  /// is retried with first trial steps 100 times shorter.
  int stall_runs = 3;
  /// Near the round-off floor of the enthalpy (|dH| below ~1e-9 of its terms), the energy
  /// difference from the lowest point so far is taken from the trapezoidal rule on gradients,
  /// accurate to O(step^3): without it the line search cannot see decreases below ~1e-16 |H|
  /// and stalls well above a 1e-10 relative residual. Larger differences use the energy itself.
  bool gradient_differences = true;
  /// Stop (Termination::stalled) instead of starting a run from a state whose stiffest
  /// interaction, lbfgs_stiffness, exceeds this many times the stiffest one short of the hard-limit
  /// barrier. A line search can end a hair from the limit (7.6e-10 from it on a 32-sphere sediment,
  /// where the barrier's curvature is 1.1e15 k_c), and the one scale every dof then gets makes the
  /// next run crawl (96309 evaluations there to a relative residual of 1e-2; runs rescale as such a
  /// contact backs off, but slowly). For a caller with a better solver to hand over to (Newton's
  /// approach); the default never stops.
  double max_barrier_stiffening = std::numeric_limits<double>::infinity();
  /// Called with the relative residual of every state that lowers the enthalpy below a run's start
  /// (progress displays): once per counted iteration.
  std::function<void(double residual)> on_lower;
  /// 0: the library sees the diagonally scaled variables alone. n > 0: each run also sees them
  /// through the Hessian of its start (factorized, shifted until positive definite;
  /// HessianPreconditioner), and a run stops after n lowering iterations so that the next one
  /// refactorizes at its own start. Those stops do not count against max_restarts.
  int precondition_every = 0;

  /// False (with the field, its value and the bound in *message) if an option is out of range.
  bool is_valid(std::string* message) const;
};

/// The library's name in messages and banners: "oedo L-BFGS", "LBFGSpp" or "NLopt".
const char* lbfgs_library_name(LbfgsLibrary library);

/// What happened inside, for logs and tests.
struct LbfgsStatistics {
  /// How each run ended, in order: the library's code, or "stop" for one of ours.
  std::vector<std::string> run_codes;
  int infeasible_trials = 0;  ///< line-search trials refused (past the hard limit, box out of domain)
  int gradient_differences = 0;  ///< evaluations whose energy difference came from the gradients
  int rescales = 0;  ///< runs stopped to rescale, their start's barrier contact having backed off
  int refreshes = 0;  ///< runs stopped to refactorize the preconditioner (precondition_every)
  int stale_stops = 0;  ///< runs stopped after LbfgsRun::kStaleEvaluations without progress
  int factorizations = 0;  ///< of the preconditioner, shifts included
  bool barrier_stop = false;  ///< stopped by max_barrier_stiffening
};

/// Minimizes `enthalpy` over the dofs of `dofs` (built for `state`), starting from `state`, which
/// must be feasible (else Termination::failure, state untouched). On return `state` holds the
/// final configuration, which is feasible. `seconds` is process CPU time. `iterations` counts
/// evaluations that lowered the objective (NLopt's C API does not report its iteration count; the
/// same count serves both libraries), an upper bound on accepted L-BFGS steps; `evaluations`
/// counts enthalpy evaluations.
MinimizeSummary minimize_lbfgs(State& state, const DofMap& dofs, const Enthalpy& enthalpy,
                               const LbfgsOptions& options, LbfgsStatistics* statistics = nullptr);

/// The stiffest interaction a sphere feels: the core law's curvature at the largest overlap (the
/// hard-limit barrier makes it grow without bound), or all springs of the most bonded sphere.
double lbfgs_stiffness(const State& state, const DofMap& dofs, const Model& model, double max_overlap);

/// The objective the library sees, exposed so that tests can check its chain rule. Variables u are a
/// scaled tangent displacement from a reference state, x = S u (translations, rotation vectors,
/// wall heights, box strain, as in apply_step), and f(u) = c (H(ref + S u) - H(ref)).
/// S and c are chosen so that NLopt's fixed test max|df/du| <= 1e-8 sits kappa >= 1e-7 / tolerance
/// times below the relative residual (it can only fire past our tolerance), and a unit
/// steepest-descent step moves a sphere by F / K (K the stiffest spring or core: a sane first
/// line-search trial). kappa is a power of two, under which both libraries' L-BFGS is covariant, so
/// that from one start every tolerance follows the same path, a tighter one going further along it.
class LbfgsObjective {
 public:
  /// stiffness: K above, e.g. lbfgs_stiffness(reference, ...).
  /// norm: which Residual size Point::relative_residual holds.
  LbfgsObjective(const State& reference, const DofMap& dofs, const Enthalpy& enthalpy, double tolerance,
                 double stiffness, ResidualNorm norm = ResidualNorm::max);

  struct Point {
    bool feasible = false;
    double energy = 0.0;             ///< H at the point (simulation units), +inf if infeasible
    double energy_terms = 0.0;       ///< sum of |term|: the scale of H's round-off
    Eigen::VectorXd gradient;        ///< df/du (empty if infeasible)
    double relative_residual = 0.0;  ///< Residual::relative (or relative_rms) of the gradient
    double max_overlap = 0.0;        ///< largest pair or wall overlap at the point
  };

  /// H and its derivatives at ref + S u. Outside the domain (past the hard limit, a periodic box
  /// too small for the neighbour search, or a box strain beyond +-1 from the reference, which a
  /// run's extrapolating line search would otherwise push to absurd boxes) the point is infeasible.
  Point evaluate(Eigen::Ref<const Eigen::VectorXd> u);  // a Ref: NLopt's and LBFGSpp's buffers, uncopied
  /// c (H(ref + S u) - h0): the objective for a given energy.
  double value(double energy, double h0) const { return scale_energy_ * (energy - h0); }
  State state_at(const Eigen::VectorXd& u) const;
  /// From now on u is seen through p (not owned; nullptr: no preconditioner): x = S T u, df/du =
  /// T' c S dH/dx. The Hessian p factorizes is that of f in v = T u, i.e. c S H S.
  void precondition(detail::HessianPreconditioner* p) { pre_ = p; }
  int size() const { return dofs_.size; }
  const Model& model() const { return enthalpy_.model(); }
  const Eigen::VectorXd& variable_scale() const { return scale_; }
  double energy_scale() const { return scale_energy_; }

 private:
  const State& reference_;
  const DofMap& dofs_;
  const Enthalpy& enthalpy_;
  State work_;             ///< reference + S u of the last evaluation (pins and bonds shared in value)
  bool rotates_;           ///< any rotation dofs: else work_'s orientations stay the reference's
  ResidualNorm norm_;
  Eigen::VectorXd scale_;  ///< S, diagonal
  double scale_energy_;    ///< c
  detail::HessianPreconditioner* pre_ = nullptr;
};

}  // namespace oedo
