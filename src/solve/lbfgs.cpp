// L-BFGS in runs (lbfgs_run.hpp), each driven by oedo's own driver, LBFGSpp or NLopt
// (LbfgsOptions::library). The driver only ever sees scaled displacements from a reference state
// (optionally through the Hessian preconditioner, LbfgsOptions::precondition_every); between runs
// the reference moves to the best point (rebase), so rotation vectors stay small and each run
// starts with a fresh memory (and a fresh preconditioner). The stop that counts is ours (the
// relative residual); the driver's own stops restart.
#include "oedo/solve/lbfgs.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <exception>
#include <limits>
#include <memory>
#include <sstream>
#include <utility>

#include "cholmod_wrap.hpp"
#include "hessian_preconditioner.hpp"
#include "lbfgs_run.hpp"
#include "oedo/energy/core_law.hpp"
#include "oedo/energy/rotation.hpp"

namespace oedo {

bool LbfgsOptions::is_valid(std::string* message) const {
  auto fail = [&](const std::string& what) {
    if (message) *message = what;
    return false;
  };
  std::ostringstream out;
  if (!(tolerance > 0.0 && tolerance < 1.0))
    return fail((out << "lbfgs.tolerance = " << tolerance << " must lie in (0, 1)", out.str()));
  if (max_evaluations < 1)
    return fail((out << "lbfgs.max_evaluations = " << max_evaluations << " must be >= 1", out.str()));
  if (memory < 1 || memory > 1000)
    return fail((out << "lbfgs.memory = " << memory << " must lie in [1, 1000]", out.str()));
  if (max_restarts < 0)
    return fail((out << "lbfgs.max_restarts = " << max_restarts << " must be >= 0", out.str()));
  if (stall_runs < 1) return fail((out << "lbfgs.stall_runs = " << stall_runs << " must be >= 1", out.str()));
  if (precondition_every < 0)
    return fail((out << "lbfgs.precondition_every = " << precondition_every << " must be >= 0", out.str()));
  if (!(max_barrier_stiffening >= 1.0))
    return fail((out << "lbfgs.max_barrier_stiffening = " << max_barrier_stiffening << " must be >= 1", out.str()));
  return true;
}

namespace {

// A run rescales once the barrier curvature that set its scale has fallen this many times.
constexpr double kRescaleRatio = 100.0;

double cpu_seconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

std::string sci(double v) {
  std::ostringstream o;
  o.precision(3);
  o << std::scientific << v;
  return o.str();
}

}  // namespace

const char* lbfgs_library_name(LbfgsLibrary library) {
  switch (library) {
    case LbfgsLibrary::nlopt: return "NLopt";
    case LbfgsLibrary::oedo: return "oedo L-BFGS";
    case LbfgsLibrary::lbfgspp: break;
  }
  return "LBFGSpp";
}

double lbfgs_stiffness(const State& state, const DofMap& dofs, const Model& model, double max_overlap) {
  int most_bonds = 0;
  if (dofs.rotating_spheres() > 0)
    for (int c : state.bonds.count_per_sphere(state.size())) most_bonds = std::max(most_bonds, c);
  return std::max({model.k_c, core_law(max_overlap, model).d2, model.k * most_bonds, model.k});
}

LbfgsObjective::LbfgsObjective(const State& reference, const DofMap& dofs, const Enthalpy& enthalpy,
                               double tolerance, double stiffness, ResidualNorm norm)
    : reference_(reference),
      dofs_(dofs),
      enthalpy_(enthalpy),
      work_(reference),
      rotates_(std::any_of(dofs.rotation.begin(), dofs.rotation.end(), [](int r) { return r >= 0; })),
      norm_(norm) {
  const Model& m = enthalpy.model();
  const ResidualScales rs = residual_scales(reference, m, enthalpy.pressure());
  const double f0 = rs.sphere;
  // df/du_k = c S_k g_k = kappa g_k / scale_k (at least): NLopt's max|df/du| <= 1e-8 then means
  // a relative residual below sqrt(3) 1e-8 / kappa <= tolerance / 5.8. kappa scales u and f by
  // powers of two, exactly, and NLopt's iterates scale with them: the path does not depend on the
  // tolerance. With kappa = 1e-7 / tolerance itself, one ulp of tolerance took 4000 spheres near
  // jamming (bench/peer, phi = 0.645, seed 1) from 9018 iterations to 26149.
  const double kappa = std::exp2(std::ceil(std::log2(std::max(1.0, 1e-7 / tolerance))));
  const double sigma = f0 / (kappa * stiffness);
  scale_energy_ = kappa / (f0 * sigma);
  scale_ = Eigen::VectorXd::Constant(dofs.size, sigma);
  for (int r : dofs.rotation)
    if (r >= 0) scale_.segment<3>(r).setConstant(sigma / rs.lever);
  const double wall = sigma * std::max(1.0, f0 / rs.wall);
  if (dofs.wall_bottom >= 0) scale_[dofs.wall_bottom] = wall;
  if (dofs.wall_top >= 0) scale_[dofs.wall_top] = wall;
  if (dofs.box_strain >= 0) {
    // A strain moves the far face by L eps: in length units it is a displacement like the others.
    const int first = dofs.box_mode == BoxMode::iso ? 0 : 2;
    const double length = reference.box.length.segment(first, 3 - first).maxCoeff();
    scale_[dofs.box_strain] = sigma * std::max(1.0 / length, f0 / rs.box);
  }
}

State LbfgsObjective::state_at(const Eigen::VectorXd& u) const {
  State s = reference_;
  apply_step(s, dofs_, scale_.cwiseProduct(pre_ ? pre_->to_v(u) : u));
  return s;
}

LbfgsObjective::Point LbfgsObjective::evaluate(Eigen::Ref<const Eigen::VectorXd> u) {
  Point p;
  p.energy = std::numeric_limits<double>::infinity();
  // Only the kinematics change between evaluations: copying them (not the pins, not the bonds)
  // keeps an evaluation O(N).
  work_.walls = reference_.walls;
  work_.box = reference_.box;
  Eigen::VectorXd step;  // S u; only the box strain's and the rotations' chain rules read it again
  if (!rotates_ && dofs_.box_strain < 0 && !pre_) {
    // Translations (and walls) alone: x_ref + S u in one pass, apply_step's sums without the step
    // vector and the copy of the positions (three passes over 3N doubles at every evaluation).
    for (std::size_t i = 0; i < dofs_.translation.size(); ++i) {
      const int t = dofs_.translation[i];
      work_.position[i] = reference_.position[i] + scale_.segment<3>(t).cwiseProduct(u.segment<3>(t));
    }
    if (dofs_.wall_bottom >= 0) work_.walls.bottom += scale_[dofs_.wall_bottom] * u[dofs_.wall_bottom];
    if (dofs_.wall_top >= 0) work_.walls.top += scale_[dofs_.wall_top] * u[dofs_.wall_top];
  } else {
    // Not one product of a ternary: that copied u whenever there is no preconditioner.
    step = pre_ ? scale_.cwiseProduct(pre_->to_v(u)).eval() : scale_.cwiseProduct(u).eval();
    work_.position = reference_.position;
    if (rotates_) work_.orientation = reference_.orientation;  // else never changed: apply_step turns none
    if (dofs_.box_strain >= 0 && !(std::abs(step[dofs_.box_strain]) <= 1.0)) return p;
    apply_step(work_, dofs_, step);
  }
  const Model& m = enthalpy_.model();
  Evaluation ev = enthalpy_.evaluate(work_, dofs_, Need::gradient);
  if (!ev.feasible || !std::isfinite(ev.energy.total())) return p;
  p.feasible = true;
  p.energy = ev.energy.total();
  p.energy_terms = std::abs(ev.energy.bonds) + std::abs(ev.energy.core) + std::abs(ev.energy.walls) +
                   std::abs(ev.energy.load);
  p.max_overlap = ev.max_overlap;
  p.relative_residual =
      relative_residual(ev.gradient, dofs_, residual_scales(work_, m, enthalpy_.pressure()), norm_);

  // Back to u: x = D(eps) (x0 + y) gives dH/dy = D dH/dx; exp(theta + d) = exp(J_l d) exp(theta)
  // gives dH/dtheta = J_l^T (local torque gradient); walls and strain add, so they chain as 1.
  Eigen::VectorXd g = std::move(ev.gradient);  // not needed after this
  if (dofs_.box_strain >= 0) {
    const double stretch = std::exp(step[dofs_.box_strain]);
    const int first = dofs_.box_mode == BoxMode::iso ? 0 : 2;
    for (int t : dofs_.translation)
      for (int c = first; c < 3; ++c) g[t + c] *= stretch;
  }
  for (int r : dofs_.rotation)
    if (r >= 0) g.segment<3>(r) = (left_jacobian(step.segment<3>(r)).transpose() * g.segment<3>(r)).eval();
  g = scale_energy_ * scale_.cwiseProduct(g);  // coefficient-wise: in place, no temporary
  p.gradient = std::move(g);
  if (pre_) p.gradient = pre_->gradient_to_u(p.gradient);
  return p;
}

namespace {

/// The Hessian of the objective in its variables v (before preconditioning) at the reference,
/// c S H S, from the reference's evaluation `at` (with its Hessian), factorized. Its rotation block
/// omits the gradient's second-order chain term, as Newton's Hessian does: a preconditioner only
/// needs to be close.
std::unique_ptr<detail::HessianPreconditioner> make_preconditioner(const Evaluation& at, const DofMap& dofs,
                                                                   const LbfgsObjective& objective) {
  Eigen::SparseMatrix<double> h = detail::upper_from_triplets(at.triplets, dofs.size);
  // c S H S entry by entry (not through a scale sqrt(c) S, which rounds differently and, the
  // fresh collapse being a branch point, would move every measured path).
  const Eigen::VectorXd& s = objective.variable_scale();
  const double c = objective.energy_scale();
  for (int col = 0; col < h.outerSize(); ++col)
    for (Eigen::SparseMatrix<double>::InnerIterator it(h, col); it; ++it)
      it.valueRef() *= c * s[it.row()] * s[it.col()];
  // The objective's stiffest curvature is about 1 by its scaling (LbfgsObjective). Through T,
  // NLopt's own gradient test sees L^-1 of the scaled gradient and may fire earlier than
  // LbfgsObjective's scaling intends; that only ends the run, which restarts like any NLopt stop:
  // converged is still decided by our residual test alone.
  return std::make_unique<detail::HessianPreconditioner>(h, Eigen::VectorXd(), dofs.groups(), 1e-6, 1e6);
}

}  // namespace

MinimizeSummary minimize_lbfgs(State& state, const DofMap& dofs, const Enthalpy& enthalpy,
                               const LbfgsOptions& options, LbfgsStatistics* statistics) {
  LbfgsStatistics ignored;
  LbfgsStatistics& stats = statistics ? *statistics : ignored;
  stats = {};
  const double t0 = cpu_seconds();
  MinimizeSummary summary;
  auto finish = [&](Termination t, const std::string& message) {
    summary.termination = t;
    summary.message = message;
    summary.seconds = cpu_seconds() - t0;
    return summary;
  };
  std::string invalid;
  if (!options.is_valid(&invalid)) return finish(Termination::failure, "invalid options: " + invalid);
  if (dofs.size != DofMap::build(state, enthalpy.model()).size)
    return finish(Termination::failure, "the DofMap was not built for this state");

  const std::string library = lbfgs_library_name(options.library);
  State reference = state;
  int runs = 0, idle_runs = 0, refresh_runs = 0, rescale_runs = 0;
  // Grows 100-fold after each run that could not lower the enthalpy: PLIS's line search halves a
  // refused trial at most ten times, so its first trial must not be far too long.
  double stiffening = 1.0;
  std::string last_code = "none";
  std::string barrier_stop;
  bool converged = false;

  while (true) {
    const int budget = options.max_evaluations - summary.evaluations;
    if (dofs.size == 0 || budget <= 1) break;
    if (!enthalpy.model().box_in_domain(reference.box))
      return finish(Termination::failure,
                    fmt::format("the start state is infeasible: a periodic box length is not above {:.6g}, twice "
                                "the reach of the neighbour searches",
                                enthalpy.model().min_periodic_length()));
    // With a preconditioner the start's evaluation also brings the Hessian it factorizes.
    const Evaluation start =
        enthalpy.evaluate(reference, dofs, options.precondition_every > 0 ? Need::hessian : Need::value);
    ++summary.evaluations;
    if (!start.feasible)
      return finish(Termination::failure, "the start state is infeasible: overlap " + sci(start.max_overlap) +
                                              " at or past the hard limit " + sci(enthalpy.model().delta_max));
    const double short_of_barrier = lbfgs_stiffness(reference, dofs, enthalpy.model(), 0.0);
    const double stiffest = detail::lbfgs_stiffness_at(short_of_barrier, start.max_overlap, enthalpy.model());
    if (stiffest > options.max_barrier_stiffening * short_of_barrier) {
      barrier_stop = fmt::format("a contact {} from the hard limit makes the core {} times stiffer than anything "
                                 "short of the barrier (lbfgs.max_barrier_stiffening = {})",
                                 sci(enthalpy.model().delta_max - start.max_overlap), sci(stiffest / short_of_barrier),
                                 sci(options.max_barrier_stiffening));
      stats.barrier_stop = true;
      break;
    }
    const double stiffness = stiffening * stiffest;
    LbfgsObjective objective(reference, dofs, enthalpy, options.tolerance, stiffness, options.norm);
    std::unique_ptr<detail::HessianPreconditioner> preconditioner;
    if (options.precondition_every > 0) {
      preconditioner = make_preconditioner(start, dofs, objective);
      stats.factorizations += preconditioner->factorizations();
      if (preconditioner->ok()) objective.precondition(preconditioner.get());
    }
    // What is left for the run once the start is paid for (at least 1: budget > 1 above).
    const int run_budget = options.max_evaluations - summary.evaluations;

    detail::LbfgsRun run;
    run.objective = &objective;
    run.options = &options;
    // One scale for every dof, set by a contact deep in the barrier, shrinks all of them by the
    // contact's curvature: rescale once the contact has backed off (by 100 in curvature, a factor
    // 10 in its distance to the limit). Without, a pair started 1e-9 from the limit kept its 1e15
    // k_c scale and 200000 evaluations left the relative residual at 5.
    run.short_of_barrier = short_of_barrier;
    if (preconditioner && preconditioner->ok()) run.refresh_after = options.precondition_every;
    if (stiffest > kRescaleRatio * run.short_of_barrier) run.rescale_below = stiffest / kRescaleRatio;
    run.max_evaluations = run_budget;
    const detail::LbfgsRunEnd end =
        options.library == LbfgsLibrary::nlopt  ? detail::run_with_nlopt(run, dofs.size, options.memory)
        : options.library == LbfgsLibrary::oedo ? detail::run_fused(run, dofs.size, options.memory)
                                                : detail::run_with_lbfgspp(run, dofs.size, options.memory);
    ++runs;
    summary.evaluations += run.evaluations;
    summary.iterations += std::max(0, run.lowered - 1);
    last_code = run.converged    ? "the residual test"
                : run.went_stale ? fmt::format("{} evaluations in a row without a lowering or a lower residual",
                                               detail::LbfgsRun::kStaleEvaluations)
                                 : end.code;
    stats.run_codes.push_back(end.code);
    stats.infeasible_trials += run.infeasible;
    stats.gradient_differences += run.gradient_differences;

    if (!run.error.empty()) {
      if (run.have_base) state = objective.state_at(run.base_u);
      return finish(Termination::failure, "enthalpy evaluation threw: " + run.error);
    }
    if (!run.have_base)
      return finish(Termination::failure, library + " ended (" + end.code + ") without a feasible evaluation");
    if (run.nonfinite) {
      state = objective.state_at(run.base_u);
      return finish(Termination::failure, "non-finite gradient at a feasible point");
    }
    if (run.converged) {
      reference = objective.state_at(run.converged_u);
      converged = true;
      break;
    }
    // A rescale or refresh stop follows a lowering, so the run counts as progressed below.
    if (run.rescale) {
      ++stats.rescales;
      ++rescale_runs;
    }
    if (run.refresh) {
      ++stats.refreshes;
      ++refresh_runs;
    }
    // A run that stopped making progress (LbfgsRun::went_stale) did not progress.
    if (run.went_stale) ++stats.stale_stops;
    const bool progressed = run.lowered > 1 && !run.went_stale;
    reference = objective.state_at(run.base_u);
    if (end.fatal) {
      state = reference;
      return finish(Termination::failure, library + " failed: " + end.code);
    }
    idle_runs = progressed ? 0 : idle_runs + 1;
    stiffening = progressed ? 1.0 : 100.0 * stiffening;
    if (summary.evaluations >= options.max_evaluations) break;
    if (idle_runs >= options.stall_runs || runs - refresh_runs - rescale_runs > options.max_restarts) break;
  }

  state = reference;
  const Evaluation final_eval = enthalpy.evaluate(state, dofs, Need::gradient);
  ++summary.evaluations;
  summary.enthalpy = final_eval.energy.total();
  summary.residual = measure_residual(final_eval.gradient, dofs,
                                      residual_scales(state, enthalpy.model(), enthalpy.pressure()));
  const double reached = relative_residual(summary.residual, options.norm);
  const std::string residual =
      std::string(options.norm == ResidualNorm::rms ? "rms relative residual " : "relative residual ") + sci(reached);
  const std::string tol = sci(options.tolerance);
  const std::string where = " after " + std::to_string(runs) + " " + library + " run(s), " +
                            std::to_string(summary.evaluations) + " evaluations";
  if (reached <= options.tolerance)
    return finish(Termination::converged, residual + " <= " + tol + where + "; stopped by " + last_code);
  if (converged)  // cannot happen unless evaluate() is not a function of the state alone
    return finish(Termination::failure, residual + " > " + tol + " at the returned state, although the same "
                                            "state passed the residual test inside the run");
  if (!barrier_stop.empty())
    return finish(Termination::stalled, residual + " > " + tol + ": " + barrier_stop + where);
  if (summary.evaluations >= options.max_evaluations)
    return finish(Termination::max_iterations, residual + " > " + tol + ": evaluation budget " +
                                                   std::to_string(options.max_evaluations) +
                                                   " exhausted" + where + "; the last run ended with " + last_code);
  if (idle_runs >= options.stall_runs)
    return finish(Termination::stalled, residual + " > " + tol + ": " + std::to_string(idle_runs) +
                                            " run(s) in a row did not lower the enthalpy beyond its round-off" + where +
                                            "; the last ended with " + last_code);
  return finish(Termination::stalled, residual + " > " + tol + ": restarts exhausted (" +
                                          std::to_string(options.max_restarts) + ")" + where +
                                          "; the last run ended with " + last_code);
}

}  // namespace oedo
