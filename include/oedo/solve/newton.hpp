#pragma once
// Sparse Newton minimization of the enthalpy at fixed bond topology and slab membership, with
// CHOLMOD. Converged means Residual::relative <= tolerance, or, when the trust region has collapsed,
// that every residual component is within what double precision resolves (the round-off floor:
// |g_d| <= tolerance * scale_d + floor_factor * eps * L_d * sum over terms of |H_dd|, L_d = 2a + the
// largest |x| along d's axis among the sphere (or wall) and everything it interacts with, for
// positions and walls, 2 for rotations, 1 for the box strain (src/solve/roundoff_floor.hpp), or
// noise_factor times the rounding measured at a stall, where that is larger
// (NewtonOptions::noise_shifts); at
// small loads it lies above tolerance * pi a^2 P, and such a stop says so in its message).
// Certified means, in addition, that the final Hessian (exact zero modes aside) has no eigenvalue
// below -certify_shift on the Jacobi scale.
// Every accepted state is feasible (no overlap past the hard limit).
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <functional>
#include <string>
#include <vector>

#include "oedo/energy/dof_map.hpp"
#include "oedo/energy/enthalpy.hpp"
#include "oedo/model/state.hpp"
#include "oedo/scene/scene.hpp"
#include "oedo/solve/summary.hpp"

namespace oedo {

/// Trust-region Newton with a shifted Hessian: each step solves (H + mu D) p = -g on the dofs left
/// after pinning the three global translations, with a shift mu >= min_shift that makes H + mu D
/// positive definite (tried from a quarter of the last accepted mu upward, times 10 per failure),
/// and cuts p to |p| <= radius (so the pure Newton step where H is convex and the step fits). Once
/// a step is refused within an iteration, mu is instead fitted to the shrunken radius (the
/// Levenberg-Marquardt curve, which turns the step towards steepest descent). D_ii = max(|H_ii|,
/// diagonal_floor * kappa * m_i), kappa the median of |H_ii| / m_i, m_i the squared length of dof i
/// (1 for translations and walls, a^2 for rotations, L^2 for the box strain). |p| = max_i |p_i|
/// sqrt(m_i): the largest move of a sphere, wall, pin (a |rotation|) or box face (L |strain|), in
/// simulation lengths.
struct NewtonOptions {
  /// Stop when Residual::relative <= tolerance at an accepted (or the starting) state.
  double tolerance = 1e-10;
  /// Accepted steps (plus saddle escapes); reaching it ends as Termination::max_iterations.
  int max_iterations = 500;

  /// mu of the first factorization; later iterations start from a quarter of the last accepted mu.
  double initial_shift = 1e-4;
  /// mu never drops below this: it keeps H + mu D regular along exact local zero modes (rattlers,
  /// a sphere's spin about its only bond), where the gradient vanishes and the step should too.
  double min_shift = 1e-10;
  /// No positive definite H + mu D with mu <= max_shift ends the solve as Termination::stalled.
  double max_shift = 1e12;
  /// When H + mu D is not positive definite and no larger mu is known to work: mu = max(10 mu,
  /// indefinite_shift).
  double indefinite_shift = 1e-6;
  /// D_ii is at least diagonal_floor * kappa * m_i: a dof nothing resists yet (a wall short of
  /// contact) is damped like a typical one, so its step does not dwarf the stiff ones'.
  double diagonal_floor = 0.1;
  /// Accept a step when (actual decrease) >= accept_ratio * (decrease predicted by the quadratic
  /// model with the unshifted H). Below the enthalpy's round-off (predicted decrease under
  /// roundoff_energy * sum |terms|) a step is accepted instead when it lowers Residual::relative
  /// and does not raise H by more than that round-off.
  double accept_ratio = 1e-4;
  double roundoff_energy = 1e-14;
  /// Such a step, when refused, is one the shift damped and shorter than the radius: before the
  /// radius shrinks to a quarter of it, the undamped step (mu = min_shift) is tried, once per
  /// iteration. A residual along a mode softer than mu D is barely moved by the damped step, and
  /// the radius would collapse below the distance that mode must go (N = 512 at P/P_o = 6310:
  /// stalled at 25.8 times the floor, converges in 8 iterations; bench/README.md). false: off.
  bool undamped_retry = true;
  /// With two or more threads (the enthalpy's) and a BLAS two threads may call at once: beside each
  /// factorization of a shift, the shift tried next should it fail is factorized on a second thread
  /// (solve/shift_speculation.hpp). The same shifts in the same order either way, so the same bits;
  /// only the wall time differs. false: one factorization at a time, the default since session 28:
  /// two factorizations at once run 1.2-1.3x slower each, and once one thread's factorizations
  /// got cheaper (serial_regions, permuted_lower) that ate what the hidden failures gave: the main
  /// job's 59 first passes on two threads took 56.8 s without and 58.1-58.6 s with, three N = 2000
  /// passes 31.6 / 32.8 s without and 33.8 / 33.3 s with (bench/README.md, session 28).
  bool speculative_shifts = false;
  /// The supernodal factorizations' numeric part: 0 by CHOLMOD, n >= 1 by oedo's own
  /// (solve/supernodal_numeric.hpp), independent subtrees of supernodes and the panels of wide ones
  /// on n threads at once: the same bits on any n, not CHOLMOD's. About 5 % slower than CHOLMOD's
  /// on one thread, 1.3-2.0x faster on two at the main job's dense states (bench/README.md,
  /// session 30); equilibrate uses it from two threads on. With speculative_shifts on, CHOLMOD's
  /// (the spare factorizations are CHOLMOD's).
  int factorization_threads = 0;
  /// What a run sets factorization_threads to for energy terms on `threads` threads: the same from
  /// two on, else 0 (CHOLMOD's: as fast on one thread, and the path runs have always taken).
  static int factorization_threads_for(int threads) { return threads >= 2 ? threads : 0; }
  /// Trust radius: starts at max_step and never exceeds it; triples after a full step with ratio
  /// > 3/4 that used at least half of it, drops to a quarter of the step after a ratio < 1/4 or a
  /// rejection, and stays after a step shortened by halving (it met a contact or the hard limit,
  /// which the next Hessian holds). Stalled when it falls to a few ulps of the coordinates.
  double max_step = 0.25;
  /// A trial past the hard limit is halved, at most max_backtracks times in all; a feasible trial
  /// that fails the ratio test is halved at most ratio_backtracks times before it is rejected.
  int max_backtracks = 60;
  int ratio_backtracks = 8;
  /// The Hessian's pattern holds, from the start, the blocks of every pair within pattern_margin
  /// (simulation lengths) of touching and of every sphere within it of a wall
  /// (Enthalpy::near_contacts at the starting state), so that contacts closing during the
  /// minimization keep CHOLMOD's symbolic analysis. 0: only the blocks the Hessian fills (and those
  /// it filled before). 0.2 (a fifth of a diameter) cut the analyses of the main job's 59 later
  /// starts from 1086 to 222 and their CPU by 4 % (dense starts 10-17 %, loose ones 0-3 % dearer
  /// for the fill; bench/README.md).
  double pattern_margin = 0.2;
  /// Primal-dual curvature for contacts in the hard-limit barrier (src/solve/barrier_duals.hpp):
  /// each carries an estimate of the force it will bear, learnt from the Newton steps, and its
  /// curvature in the step's system grows by (estimate - barrier force)+ / gap, so that a step
  /// lands short of the limit instead of being halved back to it. The minimum is the enthalpy's
  /// either way. On the main job's 59 later starts: iterations 3726 -> 2514, most of it one plastic
  /// rearrangement at P/P_o = 1585 (1344 -> 222 iterations; bench/README.md).
  bool barrier_duals = true;
  /// The estimate stays within this factor of the contact's present barrier force.
  static constexpr double kBarrierDualSpread = 1e10;

  /// How each shifted system is solved: CHOLMOD's factorization, or conjugate gradients
  /// (src/solve/shifted_cg.hpp) to a relative residual of min(cg_forcing, sqrt(relative residual
  /// of the state)), so that the steps are inexact far from the minimum and tighten as it
  /// converges (an inexact Newton method, Dembo-Eisenstat-Steihaug). A direction of non-positive
  /// curvature counts as a failed factorization (the shift grows); at cg_max_iterations the last
  /// iterate is the step. The certification of the minimum stays a factorization.
  /// NewtonLinear::automatic: CG, its iterations capped at what a factorization would cost
  /// (CHOLMOD's flop count over kFactorizationSpeedup times a product with H, which costs 2 nnz(H)
  /// flops); a solve that reaches the cap gives its iterate as the step, and after
  /// kCappedSolvesBeforeFactorizing such solves in a row the minimization goes on with
  /// factorizations. The speedup is a factorization's flop rate over a CG iteration's: on this
  /// machine a factorization plus solve cost as much as 155 Jacobi CG iterations at N = 500 and 266
  /// at N = 4000 (P/P_o = 1, bench_krylov), for 696 and 2033 times a product's flops: 4.5 and 7.6.
  NewtonLinear linear = NewtonLinear::cholmod;
  double cg_forcing = 1e-2;
  int cg_max_iterations = 20000;
  static constexpr double kFactorizationSpeedup = 5.0;
  static constexpr int kMinimumCgCap = 10;
  static constexpr int kCappedSolvesBeforeFactorizing = 2;

  /// Certification threshold: eigenvalues of D^-1/2 H D^-1/2 in [-certify_shift, certify_shift)
  /// count as zero modes, below -certify_shift as negative modes, with D_ii = max(|H_ii|,
  /// certify_floor * median |H_jj|): relative to each dof's own stiffness, except dofs stiff only at
  /// round-off level (a bond at zero tension), whose round-off the scaling must not blow up.
  double certify_shift = 1e-9;
  double certify_floor = 1e-4;
  /// At a converged point with negative modes, step along the most negative direction of the
  /// certification factor (length escape_step as max_step measures it) and resume, at most this
  /// many times. 0 reports the saddle (certified false) without trying to leave it.
  int max_saddle_escapes = 20;
  double escape_step = 0.05;
  /// Count the near-zero modes of the final Hessian (MinimizeSummary::zero_modes). Certification
  /// needs only the negative ones; counting the rest costs a simplicial LDL^T, several times a
  /// Newton iteration on a dense sediment, so a caller that minimizes again at once (the bond
  /// passes of one pressure) counts once at the end with count_zero_modes() instead, where the
  /// certification has not counted them anyway (it does when none is near zero).
  bool count_zero_modes = true;

  /// Round-off floor factor (see the file comment): a force is ten to twenty floating-point
  /// operations deep, each adding an eps of its largest operand. Measured where Newton's trust
  /// region collapsed: up to 4.5 times the factor-1 floor on a 64-sphere sediment at P/P_o = 1e-5,
  /// up to 25 times at contacts pressed into the hard-limit barrier (N = 512 at P/P_o = 1e4, whose
  /// log barrier takes the distance to the limit by a subtraction). Stalls that are not round-off
  /// sit 100 times and more above it (tests/run/test_roundoff_floor.cpp). The main job's last step
  /// (N = 500, P/P_o = 1e4) stalled at 39 times the factor-1 floor when L_d took the sphere's own
  /// coordinate alone, on spheres near x = 0 bonded across the periodic boundary; with the
  /// partners' coordinates, 13.6 times.
  double floor_factor = 32.0;
  /// The estimate is short on some dofs: bench_gradient_noise measured lateral rounding up to 149
  /// times the factor-1 floor on E_d/E_o = 1e4 sediments (a tall column, whose z rounding reaches
  /// x and y through diagonal bonds). There a dof whose residual is rounding can hold the largest
  /// floor-relative residual, which then moves at random from trial to trial, so no step is seen
  /// to help the dofs that are not converged and the trust region collapses. So at such a stall
  /// Newton measures the rounding (measured_gradient_noise: this many rigid shifts of spheres and
  /// walls; 0 = never), once per minimization, takes as each dof's floor the larger of the
  /// estimate and noise_factor times the measured rounding, and goes on from a full trust radius
  /// if a residual is still above it. On those states the dofs above the estimated floor measured
  /// 0.4-2.7 times their rounding (8 shifts), except two, 302 and 1764 times: not converged.
  int noise_shifts = 8;
  double noise_factor = 4.0;

  /// Called after every accepted step with the new state and its evaluation (logging, tests).
  std::function<void(const State&, const Evaluation&)> on_accept;

  /// False, with the field, its value and the violated bound in *message, if an option is invalid.
  bool is_valid(std::string* message) const;
};

/// Counters of one minimize_newton call, beyond what MinimizeSummary carries.
struct NewtonStatistics {
  int factorizations = 0;      ///< numeric Cholesky factorizations (successful or not)
  int spare_factorizations = 0;  ///< beside them on a second thread, of the next shift (used or not; threads >= 2)
  int not_positive_definite = 0;  ///< of those (or of the CG solves), how many were not positive definite
  int cg_solves = 0;           ///< NewtonLinear::cg or automatic: shifted systems solved by conjugate gradients
  long cg_iterations = 0;      ///< their iterations (products with H) in all
  int cg_fallbacks = 0;        ///< NewtonLinear::automatic: 1 if CG reached its cap and factorizations took over
  int analyses = 0;            ///< symbolic analyses (one per distinct sparsity pattern met)
  int rejected_steps = 0;      ///< trials refused by the ratio / residual test
  int infeasible_trials = 0;   ///< trials past the hard limit, halved instead
  int saddle_escapes = 0;      ///< negative-curvature steps taken from converged saddles
  int other_side_steps = 0;    ///< steps accepted with the Hessian of a refused trial (a contact kink)
  int undamped_retries = 0;    ///< refused damped steps the enthalpy could not judge, retried at min_shift
  int pinned_modes = 0;        ///< global translations pinned (3 for N >= 1)
  int near_zero_modes = -1;    ///< final Hessian eigenvalues within +-certify_shift (pinned aside)
  double final_shift = 0.0;    ///< mu at the end
};

/// Minimizes the enthalpy over the dofs at fixed bond topology and slab membership, in place.
/// `dofs` must be built for `state`. The start must be feasible (else failure, state untouched).
/// certified = converged and no negative mode; negative_modes is also set after max_iterations or
/// stalled (-1 after a failure). zero_modes = the pinned global translations (3) + the near-zero
/// modes of the final Hessian (rattlers, unresisted spins, floppy clusters). With
/// options.count_zero_modes false they are counted only when the certification finds none near
/// zero (zero_modes = 3, the usual minimum), else -1; -1 also when the certification failed.
/// `seconds` is process CPU time (CLOCK_PROCESS_CPUTIME_ID, so BLAS threads count too).
MinimizeSummary minimize_newton(State& state, const DofMap& dofs, const Enthalpy& enthalpy,
                                const NewtonOptions& options, NewtonStatistics* statistics = nullptr);

/// The zero modes minimize_newton reports with count_zero_modes = true, at `state`: the pinned
/// global translations (3 for N >= 1) plus the eigenvalues of the final Hessian within
/// +-options.certify_shift. -1 if the count failed (a non-finite Hessian, a CHOLMOD failure).
int count_zero_modes(const State& state, const DofMap& dofs, const Enthalpy& enthalpy, const NewtonOptions& options);

/// Inertia of a symmetric matrix relative to a threshold, from CHOLMOD's simplicial LDL^T of
/// S H S +- shift I, S_ii = max(|H_ii|, floor * median |H_jj|)^-1/2 (median over unpinned nonzero
/// diagonals), pinned dofs removed (Sylvester's law: the signs of D count the eigenvalues on either
/// side of -+shift).
struct Inertia {
  bool ok = false;         ///< false if a factorization failed (see message)
  int negative = -1;       ///< eigenvalues below -shift
  int near_zero = -1;      ///< eigenvalues in [-shift, shift)
  int positive = -1;       ///< eigenvalues at or above shift
  std::string message;
};

/// What hessian_inertia counts: every class, or the negative eigenvalues only (near_zero and
/// positive stay -1). At a minimum the latter is one supernodal LL^T, about a tenth of the cost.
enum class InertiaCount { all, negative };

/// hessian: symmetric, of which the upper triangle is read (Evaluation::hessian's full matrix
/// will do); pinned: empty or one flag per row.
/// If negative_direction is given and negative > 0, it receives v with v^T H v < 0 (zero on
/// pinned rows), from the most negative pivot: v = S P^T L^-T e_k.
Inertia hessian_inertia(const Eigen::SparseMatrix<double>& hessian, double shift,
                        const std::vector<char>& pinned = {}, double floor = 1e-4,
                        Eigen::VectorXd* negative_direction = nullptr, InertiaCount count = InertiaCount::all);

}  // namespace oedo
