#include "oedo/run/equilibrate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>

#include "oedo/energy/enthalpy.hpp"
#include "oedo/energy/terms.hpp"
#include "oedo/model/bond_pass.hpp"
#include "oedo/solve/explicit_stepper.hpp"
#include "oedo/solve/lbfgs.hpp"
#include "oedo/solve/newton.hpp"
#include "oedo/solve/residual.hpp"

namespace oedo {
namespace {

/// LbfgsOptions::max_barrier_stiffening of the approach. The barrier's curvature near the limit is
/// k_c s0^2 / s^2 (s the distance to it, s0 = 0.025 by default): the main job's closest contact at
/// P/P_o = 10^4 sits at s = 1.0e-6, 3e7 times the stiffest spring bundle; 1e10 is s ~ 5e-8; a line
/// search's overshoot came to s = 7.6e-10 (5.5e13 times).
constexpr double kApproachBarrierStiffening = 1e10;
/// The same bound for L-BFGS's take-overs of a slow Newton pass (solver.newton_patience). The main
/// job's first passes from identical starts (bench_first_pass, session 19): the take-overs cost
/// 0.69-0.74x Newton's CPU where the barrier makes the core up to ~2e3 times stiffer than the
/// springs (P/P_o = 0.5-40), and 0.94-1.44x from ~2e4 on (P/P_o >= 100, every contact's overlap
/// within 1e-4 of the limit): L-BFGS crawls once the barrier sets the conditioning.
constexpr double kTakeOverBarrierStiffening = 1e4;
/// L-BFGS evaluations per dof after a Newton stall: the 12-sphere monolayer of
/// Equilibrate.NewtonStalledOnKinksIsFinishedByLbfgs needs 11 (770 for 68 dofs).
constexpr double kPolishBudget = 50.0;


double cpu_now() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

/// Counts the accepted iterations of one pressure step and reports them, if anyone listens.
class ProgressTracker {
 public:
  explicit ProgressTracker(const ProgressCallback& callback) : callback_(callback) {}
  bool listening() const { return static_cast<bool>(callback_); }
  void next_pass(int pass) { now_.pass = pass; }
  void iteration(double residual, double max_move = -1.0) {
    ++now_.iterations;
    now_.residual = residual;
    now_.max_move = max_move;
    callback_(now_);
  }

 private:
  const ProgressCallback& callback_;
  StepProgress now_;
};

/// pass: the minimize + bond pass cycle of this pressure, from 1.
MinimizeSummary minimize(State& state, const Model& model, double pressure, const Scene::Solver& solver, int pass,
                         ProgressTracker& progress) {
  const DofMap dofs = DofMap::build(state, model);
  const Enthalpy enthalpy(model, pressure, solver.threads);
  LbfgsOptions lo;
  lo.tolerance = solver.tolerance;
  lo.norm = solver.residual_norm;
  lo.max_evaluations = solver.max_evaluations;
  lo.memory = solver.lbfgs_memory;
  lo.library = solver.lbfgs_library;
  lo.precondition_every = solver.lbfgs_precondition_every;
  if (progress.listening()) lo.on_lower = [&](double residual) { progress.iteration(residual); };
  if (solver.kind == SolverKind::lbfgs) return minimize_lbfgs(state, dofs, enthalpy, lo);
  // Far from equilibrium (a fresh sediment collapsing, relative residual 1e3-4e3) Newton's trust
  // region crawls through indefinite Hessians: 3445 iterations, 32 s, for the default sediment's
  // first pass. L-BFGS covers that ground in 7407 evaluations, 6.7 s, and Newton then converges in 7
  // iterations. Near equilibrium (a settled state under the next pressure, relative residual 0.2-30)
  // Newton needs 5-500 iterations where L-BFGS needs thousands of evaluations, hence the threshold
  // (bench/README.md has the numbers).
  // L-BFGS down to `tolerance` with at most `budget` evaluations per dof.
  const auto lbfgs_leg = [&](double tolerance, double budget, double max_barrier_stiffening,
                             LbfgsStatistics* statistics) {
    LbfgsOptions leg = lo;
    leg.tolerance = tolerance;
    // L-BFGS can crawl too (a 32-sphere sediment: 109267 iterations, 50 times Newton's cost): the budget
    // bounds what the approach may cost before Newton takes over from the lowest state it found.
    leg.max_evaluations =
        static_cast<int>(std::clamp(std::ceil(budget * dofs.size), 1.0, double(solver.max_evaluations)));
    // A fresh sediment's collapse, preconditioned by the Hessian: over seeds 1-10, 1.7x cheaper
    // (bench/README.md), no budget exhausted where 4 of 10 did.
    leg.precondition_every = solver.lbfgs_approach_precondition_every;
    leg.library = solver.lbfgs_approach_library;
    // And it crawls from a state its line search left a hair from the hard limit, which Newton
    // leaves in a few dozen iterations: hand over there.
    leg.max_barrier_stiffening = max_barrier_stiffening;
    return minimize_lbfgs(state, dofs, enthalpy, leg, statistics);
  };
  // The pass's counts over all its Newton and L-BFGS runs.
  MinimizeSummary newton_total, lbfgs_total;
  int lbfgs_legs = 0;
  const auto add = [](MinimizeSummary& total, const MinimizeSummary& leg) {
    total.iterations += leg.iterations;
    total.evaluations += leg.evaluations;
    total.seconds += leg.seconds;
    total.residual = leg.residual;
  };
  const auto add_lbfgs = [&](const MinimizeSummary& leg) {
    ++lbfgs_legs;
    add(lbfgs_total, leg);
  };
  // After a bond pass the start is an equilibrium plus the bonds that pass changed; at low loads its
  // relative residual can still pass lbfgs_approach_from: E_d/E_o = 1e4 at P/P_o = 0.032, after 121
  // new bonds, spent 12.5 s in L-BFGS's whole budget where Newton alone takes 4.7 s (bench/README.md).
  const bool approach_allowed = pass == 1 || solver.lbfgs_approach_after_bond_pass;
  const bool lbfgs_on = solver.lbfgs_approach > solver.tolerance;
  if (lbfgs_on && approach_allowed &&
      (solver.lbfgs_approach_from <= 0.0 ||
       measure_residual(enthalpy.evaluate(state, dofs, Need::gradient).gradient, dofs,
                        residual_scales(state, model, pressure))
               .relative > solver.lbfgs_approach_from)) {
    const MinimizeSummary approach =
        lbfgs_leg(solver.lbfgs_approach, solver.lbfgs_approach_budget, kApproachBarrierStiffening, nullptr);
    if (approach.termination == Termination::failure) return approach;
    add_lbfgs(approach);
  }
  NewtonOptions o;
  o.tolerance = solver.tolerance;
  o.barrier_duals = solver.barrier_duals;
  o.linear = solver.newton_linear;
  o.count_zero_modes = false;  // counted once, after the pass that changed nothing (equilibrate)
  // On two or more threads the factorizations run on them too (1.1-1.2x faster there).
  o.factorization_threads = NewtonOptions::factorization_threads_for(solver.threads);
  if (progress.listening()) {
    o.on_accept = [&](const State& now, const Evaluation& ev) {
      progress.iteration(measure_residual(ev.gradient, dofs, residual_scales(now, model, pressure)).relative);
    };
  }
  // Newton, and where it is slow far from the minimum (a rearrangement), L-BFGS in turn. Tried in
  // session 19 and worse: ending the turns, or undoing the take-over, once L-BFGS falls short of
  // lbfgs_approach within its budget (one pass at P/P_o = 5012 then took 2102 iterations, 52 s;
  // bench/README.md).
  bool takeover_on = lbfgs_on && pass == 1 && solver.newton_patience > 0;
  // Decided at the start, so that a stiff packing's pass is Newton's alone, bit for bit: a Newton
  // stopped after `patience` iterations and restarted loses its trust radius and shift, which cost
  // 1.04-1.19x there even with every take-over refused.
  if (takeover_on) {
    const double max_overlap = enthalpy.evaluate(state, dofs, Need::value).max_overlap;
    takeover_on = lbfgs_stiffness(state, dofs, model, max_overlap) <=
                  kTakeOverBarrierStiffening * lbfgs_stiffness(state, dofs, model, 0.0);
  }
  MinimizeSummary finish;
  int newton_runs = 0;
  bool polished = false;
  std::string polish_note;
  for (;;) {
    const int left = solver.max_iterations - newton_total.iterations;
    o.max_iterations = takeover_on ? std::min(solver.newton_patience, left) : left;
    finish = minimize_newton(state, dofs, enthalpy, o);
    ++newton_runs;
    add(newton_total, finish);
    // Many contacts at the core's kink at once (a monolayer squeezed by the piston, ten contacts
    // within 5e-10 of touching) stall the trust region: its semismooth retry takes one kink per
    // iteration. L-BFGS needs no Hessian and converges there; Newton then certifies what it found.
    if (finish.termination == Termination::stalled && !polished) {
      polished = true;
      takeover_on = false;
      const MinimizeSummary polish = lbfgs_leg(solver.tolerance, kPolishBudget, kApproachBarrierStiffening, nullptr);
      if (polish.termination == Termination::failure) return polish;
      add_lbfgs(polish);
      polish_note = fmt::format(" (Newton stalled at {:.3g}; L-BFGS took it to {:.3g} in {} evaluations)",
                                finish.residual.relative, polish.residual.relative, polish.evaluations);
      continue;
    }
    if (!takeover_on || finish.termination != Termination::max_iterations ||
        newton_total.iterations >= solver.max_iterations)
      break;
    if (finish.residual.relative <= solver.lbfgs_approach) {
      takeover_on = false;  // close enough for Newton's quadratic convergence: no more take-overs
      continue;
    }
    LbfgsStatistics stats;
    const MinimizeSummary takeover =
        lbfgs_leg(solver.lbfgs_approach, solver.lbfgs_takeover_budget, kTakeOverBarrierStiffening, &stats);
    if (takeover.termination == Termination::failure) return takeover;
    add_lbfgs(takeover);
    if (stats.barrier_stop) takeover_on = false;  // too stiff for L-BFGS; it will not get softer in this pass
  }
  finish.iterations = newton_total.iterations + lbfgs_total.iterations;
  finish.evaluations = newton_total.evaluations + lbfgs_total.evaluations;
  finish.seconds = newton_total.seconds + lbfgs_total.seconds;
  finish.message += polish_note;
  // Newton's message counts its last run only.
  if (newton_runs > 1)
    finish.message += fmt::format(" (Newton in {} runs, {} iterations in all)", newton_runs, newton_total.iterations);
  // A polish alone has said what it did (polish_note).
  if (lbfgs_legs == 1 && !polished)
    finish.message += fmt::format(" (after L-BFGS down to {:.3g} in {} evaluations)", lbfgs_total.residual.relative,
                                  lbfgs_total.evaluations);
  else if (lbfgs_legs > 1)
    finish.message += fmt::format(" (after L-BFGS in {} runs, the last down to {:.3g}, {} evaluations in all)",
                                  lbfgs_legs, lbfgs_total.residual.relative, lbfgs_total.evaluations);
  return finish;
}

}  // namespace

StepReport equilibrate(State& state, const Model& model, double p, const Scene::Solver& solver,
                       const ProgressCallback& callback, const PassCallback& on_pass) {
  ProgressTracker progress(callback);
  const auto wall0 = std::chrono::steady_clock::now();
  const double cpu0 = cpu_now();
  const double pressure = p * model.P_o;
  StepReport r;
  r.pressure = p;
  r.threads = solver.threads;
  if (model.loading == LoadingModel::slab) state.slab = slab_membership(state, model.a);

  if (solver.kind == SolverKind::explicit_stepper) {
    ExplicitOptions o;
    if (solver.explicit_alpha_max > 0) o.alpha_max = solver.explicit_alpha_max;
    o.move_cap = solver.explicit_move_cap;
    o.stop_displacement = solver.explicit_stop_displacement;
    o.stop_steps = solver.explicit_stop_steps;
    o.max_steps = solver.explicit_max_steps;
    if (progress.listening()) o.on_step = [&](const ExplicitStep& step) { progress.iteration(-1.0, step.max_move); };
    const ExplicitResult e = relax_explicit(state, model, pressure, o);
    r.last = e.summary;
    r.iterations = e.summary.iterations;
    r.passes = 1;
    r.created = e.bonds.created;
    r.broken = e.bonds.broken;
    r.dissipated = e.bonds.dissipated / model.E_o;
    r.settled = e.summary.termination == Termination::converged;
    r.message = e.summary.message;
  } else {
    for (r.passes = 1; r.passes <= solver.max_passes; ++r.passes) {
      progress.next_pass(r.passes);
      r.last = minimize(state, model, pressure, solver, r.passes, progress);
      r.iterations += r.last.iterations;
      if (r.last.termination == Termination::failure) {
        if (on_pass) on_pass({r.passes, r.last, 0, 0});
        r.message = "minimization failed: " + r.last.message;
        break;
      }
      const BondPassReport pass = bond_pass(state, model);
      if (on_pass) on_pass({r.passes, r.last, pass.created, pass.broken});
      r.created += pass.created;
      r.broken += pass.broken;
      r.dissipated += pass.dissipated / model.E_o;
      bool slab_changed = false;
      if (model.loading == LoadingModel::slab) {
        SlabMembership now = slab_membership(state, model.a);
        slab_changed = now != state.slab;
        state.slab = std::move(now);
      }
      if (!pass.changed() && !slab_changed) {
        r.settled = r.last.termination == Termination::converged;
        r.message = r.last.message;
        // The last pass's certification counted them when none is near zero (the usual minimum).
        if (solver.kind == SolverKind::newton) {
          if (r.last.zero_modes < 0)
            r.last.zero_modes =
                count_zero_modes(state, DofMap::build(state, model), Enthalpy(model, pressure, solver.threads), {});
          r.message += fmt::format("; zero modes: {}", r.last.zero_modes);
        }
        break;
      }
    }
    if (r.passes > solver.max_passes) {
      r.passes = solver.max_passes;
      r.message = "bond passes did not settle within solver.max_passes = " + std::to_string(solver.max_passes) +
                  " (the topology may cycle)";
    }
  }
  // A box compressed onto the domain limit rests against it, not in equilibrium: say so.
  for (int c = 0; c < 3; ++c)
    if (state.box.periodic(c) && model.loading == LoadingModel::bulk &&
        state.box.length[c] < 1.01 * model.min_periodic_length()) {
      r.settled = false;
      r.message = fmt::format(
          "the periodic box is held at L = {:.6g} along axis {} by the model's domain limit {:.6g} (twice the reach "
          "of the neighbour searches, below which minimum images are not unique): this is not an equilibrium; use "
          "more spheres or a larger box",
          state.box.length[c], "xyz"[c], model.min_periodic_length());
      break;
    }
  // Without the hard limit a soft core may let the pistons pass each other under a large load: the
  // enthalpy still has a minimum there, but no physical state.
  if (model.loading == LoadingModel::piston && !(state.walls.top > state.walls.bottom)) {
    r.settled = false;
    r.message = fmt::format(
        "the pistons crossed (H = {:.6g}): the soft core (k_c = {:.6g}{}) cannot bear P/P_o = {:g}; keep "
        "core.hard_limit = true or raise core.c_core",
        state.walls.top - state.walls.bottom, model.k_c, model.hard_limit ? "" : ", core.hard_limit = false", p);
  }
  r.observed = observe(state, model, p);
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  r.cpu_seconds = cpu_now() - cpu0;
  return r;
}

std::map<std::string, double> StepReport::columns() const {
  const Observables& o = observed;
  const Residual& res = last.residual;
  return {
      {"step", double(step)},
      {"pressure", pressure},
      {"phi", o.phi},
      {"height", o.height},
      {"enthalpy", o.energy.total()},
      {"energy_bonds", o.energy.bonds},
      {"energy_core", o.energy.core},
      {"energy_walls", o.energy.walls},
      {"energy_load", o.energy.load},
      {"dissipated", dissipated},
      {"bonds", double(o.bonds)},
      {"bonds_created", double(created)},
      {"bonds_broken", double(broken)},
      {"contacts", double(o.contacts)},
      {"contacts_per_particle", o.contacts_per_particle()},
      {"bonded_neighbours_per_particle", o.bonded_neighbours_per_particle()},
      {"rattlers", double(o.rattlers)},
      {"max_overlap", o.max_overlap},
      {"force_max", res.force_max},
      {"force_rms", res.force_rms},
      {"torque_max", res.torque_max},
      {"torque_rms", res.torque_rms},
      {"residual_relative", res.relative},
      {"residual_relative_rms", res.relative_rms},
      {"residual_floor", res.floor},
      {"residual_floor_ratio", res.floor_ratio},
      {"iterations", double(iterations)},
      {"passes", double(passes)},
      {"threads", double(threads)},
      {"settled", settled ? 1.0 : 0.0},
      {"termination", double(static_cast<int>(last.termination))},
      {"certified", last.certified ? 1.0 : 0.0},
      {"negative_modes", double(last.negative_modes)},
      {"zero_modes", double(last.zero_modes)},
      {"wall_seconds", wall_seconds},
      {"cpu_seconds", cpu_seconds},
  };
}

}  // namespace oedo
