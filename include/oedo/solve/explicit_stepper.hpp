#pragma once
// The paper's explicit reference relaxation (Sec. II F-G): overdamped steps dr = alpha F,
// dtheta = beta M, with the bonds, slab membership and dofs updated after every step, until the
// paper's displacement rule fires. That rule is not a force tolerance: the residual really left
// is measured and reported, whatever it is. Overlaps never pass the hard limit.
#include <functional>
#include <string>

#include "oedo/model/bond_pass.hpp"
#include "oedo/model/model.hpp"
#include "oedo/model/state.hpp"
#include "oedo/solve/summary.hpp"

namespace oedo {

/// What one accepted step did, for observers (logs, tests).
struct ExplicitStep {
  int step = 0;            ///< 1-based
  double alpha = 0.0;      ///< alpha used (after any halving)
  double max_move = 0.0;   ///< largest translation of a sphere, a wall, or the box's far face
  double mean_move = 0.0;  ///< mean translation over spheres
  int halvings = 0;        ///< times alpha was halved to keep the step feasible
  int quiet = 0;           ///< consecutive steps so far below the stop displacement
  const State* state = nullptr;  ///< the state after the step and its updates
};

struct ExplicitOptions {
  /// Largest translation per step, a/10 with a = 1/2 (paper Sec. II G): alpha = move_cap / max|F|.
  double move_cap = 0.05;
  /// Stability cap on alpha [length / force]; 0 = default_alpha_max(model, n_t). Without a cap
  /// the largest move is always move_cap and the stop rule can never fire.
  double alpha_max = 0.0;
  /// Stop when the largest and the mean move stay below this (a/100) ...
  double stop_displacement = 0.005;
  /// ... for this many consecutive steps.
  int stop_steps = 20;
  int max_steps = 1000000;
  /// Halvings of alpha allowed for one step that would pass the hard limit (or shrink a periodic
  /// box below what the neighbour search accepts); beyond that the relaxation fails.
  int max_halvings = 60;
  /// Called after every accepted step, if set.
  std::function<void(const ExplicitStep&)> on_step;

  bool is_valid(std::string* message) const;
};

struct ExplicitResult {
  /// termination converged = the displacement rule fired (not a force tolerance); iterations =
  /// steps; evaluations = gradient evaluations; residual = what is left at the final state.
  MinimizeSummary summary;
  BondPassReport bonds;     ///< summed over all steps
  int slab_changes = 0;     ///< sphere slab-membership changes summed over all steps
  double alpha_max = 0.0;   ///< the cap in effect
  double largest_alpha = 0.0;
  int halvings = 0;         ///< summed over all steps
};

/// The default stability cap: a gradient step x -= alpha grad H is stable while alpha < 2 /
/// lambda_max(H). Gershgorin bounds lambda_max by 2 z K for a sphere with z neighbours joined by
/// stiffness K; with the kissing number z = 12 and K = k_c + K_o (a core contact plus a full
/// bundle, K_o = k n_t l_a / 4a; K_o left out when bonds are off) this gives
/// alpha_max = 1 / (12 (k_c + K_o)). Rotations (beta a^2 = 2 alpha / 5) stay within it.
/// The hard-limit barrier is stiffer than k_c close to delta_max: there moves are limited by
/// halving instead.
double default_alpha_max(const Model& model, int pins_per_sphere);

/// Relaxes `state` at `pressure` (simulation units) by the paper's explicit steps. The slab
/// membership is recomputed after every step (and at the start if it is missing); bonds follow
/// bond_pass (breakable mode only). Walls move by alpha times their net force; a bulk box strain
/// by alpha F_eps / L^2 (its far face by alpha F_eps / L, F_eps = -dH/deps, L the largest strained
/// length). The state must start feasible.
ExplicitResult relax_explicit(State& state, const Model& model, double pressure, const ExplicitOptions& options);

}  // namespace oedo
