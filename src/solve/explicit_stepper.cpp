// The explicit reference stepper (paper Sec. II F-G), kept faithful: forces are held constant
// during a step (all spheres move at once from the same forces), alpha is set by the move cap and
// the stability cap only, and nothing else accelerates it. Each step: forces -> alpha -> move
// (halving alpha while the move would pass the hard limit) -> bond pass -> slab -> dofs.
#include "oedo/solve/explicit_stepper.hpp"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <exception>
#include <sstream>

#include "oedo/energy/dof_map.hpp"
#include "oedo/energy/enthalpy.hpp"
#include "oedo/energy/terms.hpp"
#include "oedo/solve/residual.hpp"

namespace oedo {

bool ExplicitOptions::is_valid(std::string* message) const {
  std::ostringstream out;
  auto fail = [&](const std::ostream&) {
    if (message) *message = out.str();
    return false;
  };
  if (!(move_cap > 0.0)) return fail(out << "explicit.move_cap = " << move_cap << " must be > 0");
  if (!(alpha_max >= 0.0)) return fail(out << "explicit.alpha_max = " << alpha_max << " must be >= 0 (0 = default)");
  if (!(stop_displacement > 0.0))
    return fail(out << "explicit.stop_displacement = " << stop_displacement << " must be > 0");
  if (stop_steps < 1) return fail(out << "explicit.stop_steps = " << stop_steps << " must be >= 1");
  if (max_steps < 1) return fail(out << "explicit.max_steps = " << max_steps << " must be >= 1");
  if (max_halvings < 0 || max_halvings > 200)
    return fail(out << "explicit.max_halvings = " << max_halvings << " must lie in [0, 200]");
  return true;
}

double default_alpha_max(const Model& model, int pins_per_sphere) {
  const double bundle =
      model.bond_mode == BondMode::none ? 0.0 : model.k * pins_per_sphere * model.l_a / (4.0 * model.a);
  return 1.0 / (12.0 * (model.k_c + bundle));
}

namespace {

double cpu_seconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

struct Kinematics {
  std::vector<Eigen::Vector3d> position;
  std::vector<Eigen::Quaterniond> orientation;
  Walls walls;
  PeriodicBox box;
  explicit Kinematics(const State& s) : position(s.position), orientation(s.orientation), walls(s.walls), box(s.box) {}
  void restore(State& s) const {
    s.position = position;
    s.orientation = orientation;
    s.walls = walls;
    s.box = box;
  }
};

// The moved state must stay where the model is defined: overlaps below the hard limit, and
// periodic lengths the neighbour searches of the core (2a) and of the bond pass accept.
bool admissible(const State& s, const DofMap& dofs, const Model& model) {
  if (!model.box_in_domain(s.box)) return false;
  Assembly none(dofs.size, Need::value);
  const CoreResult core = add_core_energy(s, dofs, model, none);
  const CoreResult walls = add_wall_energy(s, dofs, model, none);
  if (!std::isfinite(core.energy) || !std::isfinite(walls.energy)) return false;
  return !model.hard_limit || std::max(core.max_overlap, walls.max_overlap) < model.delta_max;
}

int strained_first_axis(const DofMap& dofs) { return dofs.box_mode == BoxMode::iso ? 0 : 2; }

}  // namespace

ExplicitResult relax_explicit(State& state, const Model& model, double pressure, const ExplicitOptions& options) {
  const double t0 = cpu_seconds();
  ExplicitResult result;
  MinimizeSummary& summary = result.summary;
  auto finish = [&](Termination t, const std::string& message) {
    summary.termination = t;
    summary.message = message;
    summary.seconds = cpu_seconds() - t0;
    return result;
  };
  std::string invalid;
  if (!options.is_valid(&invalid)) return finish(Termination::failure, "invalid options: " + invalid);

  const double alpha_max = options.alpha_max > 0.0 ? options.alpha_max : default_alpha_max(model, state.pins_per_sphere);
  result.alpha_max = alpha_max;
  const Enthalpy enthalpy(model, pressure);
  if (model.loading == LoadingModel::slab && static_cast<int>(state.slab.size()) != state.size())
    state.slab = slab_membership(state, model.a);
  DofMap dofs = DofMap::build(state, model);
  if (!admissible(state, dofs, model))
    return finish(Termination::failure, "the start state is infeasible (overlap at or past the hard limit, "
                                        "or a periodic box too small for the neighbour search)");
  Evaluation ev = enthalpy.evaluate(state, dofs, Need::gradient);
  ++summary.evaluations;

  int quiet = 0, quiet_cut = 0;  // quiet_cut: steps of the current quiet streak cut by the hard limit
  bool fired = false;
  try {
    while (summary.iterations < options.max_steps) {
      // Generalized forces: spheres, walls, and the box strain as a displacement of its far face.
      const Eigen::VectorXd force = -ev.gradient;
      double largest = 0.0;
      for (int t : dofs.translation) largest = std::max(largest, force.segment<3>(t).norm());
      if (dofs.wall_bottom >= 0) largest = std::max({largest, std::abs(force[dofs.wall_bottom]), std::abs(force[dofs.wall_top])});
      double box_length = 1.0;
      if (dofs.box_strain >= 0) {
        const int first = strained_first_axis(dofs);
        box_length = state.box.length.segment(first, 3 - first).maxCoeff();
        largest = std::max(largest, std::abs(force[dofs.box_strain]) / box_length);
      }
      double alpha = largest > 0.0 ? std::min(alpha_max, options.move_cap / largest) : alpha_max;

      const Kinematics before(state);
      Eigen::VectorXd step(dofs.size);
      int halvings = 0;
      while (true) {
        const double beta = 2.0 * alpha / (5.0 * model.a * model.a);
        step = alpha * force;
        for (int r : dofs.rotation)
          if (r >= 0) step.segment<3>(r) = beta * force.segment<3>(r);
        if (dofs.box_strain >= 0) step[dofs.box_strain] = alpha * force[dofs.box_strain] / (box_length * box_length);
        apply_step(state, dofs, step);
        if (admissible(state, dofs, model)) break;
        before.restore(state);
        if (++halvings > options.max_halvings) {
          ev = enthalpy.evaluate(state, dofs, Need::gradient);
          ++summary.evaluations;
          summary.enthalpy = ev.energy.total();
          summary.residual = measure_residual(ev.gradient, dofs, residual_scales(state, model, pressure));
          return finish(Termination::failure, "step " + std::to_string(summary.iterations + 1) + ": alpha halved " +
                                                  std::to_string(options.max_halvings) +
                                                  " times and the move still passes the hard limit");
        }
        alpha *= 0.5;
      }
      ++summary.iterations;
      result.halvings += halvings;
      result.largest_alpha = std::max(result.largest_alpha, alpha);

      double max_move = 0.0, sum_move = 0.0;
      for (int t : dofs.translation) {
        const double d = step.segment<3>(t).norm();
        max_move = std::max(max_move, d);
        sum_move += d;
      }
      if (dofs.wall_bottom >= 0)
        max_move = std::max({max_move, std::abs(step[dofs.wall_bottom]), std::abs(step[dofs.wall_top])});
      if (dofs.box_strain >= 0) max_move = std::max(max_move, std::abs(step[dofs.box_strain]) * box_length);
      const double mean_move = state.size() > 0 ? sum_move / state.size() : 0.0;

      // The paper's updates after every step: bonds, the spheres under pressure, the dofs.
      const BondPassReport pass = bond_pass(state, model);
      result.bonds.broken += pass.broken;
      result.bonds.created += pass.created;
      result.bonds.dissipated += pass.dissipated;
      if (model.loading == LoadingModel::slab) {
        SlabMembership now = slab_membership(state, model.a);
        for (int i = 0; i < state.size(); ++i) result.slab_changes += now[i] != state.slab[i];
        state.slab = std::move(now);
      }
      dofs = DofMap::build(state, model);  // a first bond adds a sphere's rotation, a last one removes it
      ev = enthalpy.evaluate(state, dofs, Need::gradient);
      ++summary.evaluations;

      // The rule is the paper's: every small step counts, also one kept small by the hard limit;
      // the message says how many of those the final streak holds.
      const bool still = max_move < options.stop_displacement && mean_move < options.stop_displacement;
      quiet = still ? quiet + 1 : 0;
      quiet_cut = still ? quiet_cut + (halvings > 0) : 0;
      if (options.on_step) options.on_step({summary.iterations, alpha, max_move, mean_move, halvings, quiet, &state});
      if (quiet >= options.stop_steps) {
        fired = true;
        break;
      }
    }
  } catch (const std::exception& e) {
    return finish(Termination::failure, std::string("explicit step threw: ") + e.what());
  }

  summary.enthalpy = ev.energy.total();
  summary.residual = measure_residual(ev.gradient, dofs, residual_scales(state, model, pressure));
  std::ostringstream msg;
  msg.precision(3);
  if (fired) {
    msg << "the paper's displacement rule fired (largest and mean move < " << options.stop_displacement << " for "
        << options.stop_steps << " steps) after " << summary.iterations
        << " steps; it is not a force tolerance: relative residual left " << std::scientific
        << summary.residual.relative;
    if (quiet_cut > 0)
      msg << "; " << quiet_cut << " of the last " << options.stop_steps
          << " steps were kept small by the hard limit, not by equilibrium";
    return finish(Termination::converged, msg.str());
  }
  msg << "step cap " << options.max_steps << " reached before the displacement rule fired; relative residual "
      << std::scientific << summary.residual.relative;
  return finish(Termination::max_iterations, msg.str());
}

}  // namespace oedo
