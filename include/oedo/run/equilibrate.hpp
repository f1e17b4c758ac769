#pragma once
// Quasistatic equilibrium at one pressure (MODEL.md "Equilibrium at one pressure"): minimize at
// fixed topology, bond pass, slab membership update, repeated until a pass changes nothing.
// The explicit reference stepper does its own updates after every step instead.
#include <functional>
#include <map>
#include <string>

#include "oedo/analysis/observables.hpp"
#include "oedo/model/model.hpp"
#include "oedo/model/state.hpp"
#include "oedo/scene/scene.hpp"
#include "oedo/solve/summary.hpp"

namespace oedo {

/// One row of the run's table: everything MODEL.md asks a run to report at a pressure.
struct StepReport {
  int step = 0;
  double pressure = 0.0;  ///< P/P_o
  Observables observed;
  double dissipated = 0.0;  ///< energy of the bonds broken at this pressure [E_o]
  int created = 0, broken = 0;
  MinimizeSummary last;     ///< the final minimization (its termination, residual, certificate)
  int iterations = 0;       ///< summed over passes
  int passes = 0;
  int threads = 1;          ///< solver.threads: the sums' rounding, so the path, depends on it
  bool settled = false;     ///< a pass changed nothing (or the explicit stop rule fired)
  std::string message;
  double wall_seconds = 0.0, cpu_seconds = 0.0;

  /// Named numeric columns, as written to /steps/<column>.
  std::map<std::string, double> columns() const;
};

/// Where a step stands, for a progress display: reported after every accepted Newton iteration,
/// every L-BFGS state that lowers the enthalpy, every explicit step.
struct StepProgress {
  int pass = 1;              ///< minimize + bond pass cycle, from 1 (the explicit stepper has one)
  int iterations = 0;        ///< accepted iterations (steps) of this pressure so far, over passes
  double residual = -1.0;    ///< relative residual of the current state; -1 explicit (not computed)
  double max_move = -1.0;    ///< explicit: the largest move of the last step [2a]; -1 otherwise
};
using ProgressCallback = std::function<void(const StepProgress&)>;

/// One minimization at fixed topology and the bond pass after it, for a log of a step's passes
/// (which pass of a slow step cost what, and how much of the network it changed).
struct PassReport {
  int pass = 1;
  MinimizeSummary minimization;  ///< with Newton, its L-BFGS approach's counts included
  int created = 0, broken = 0;   ///< by the bond pass after it (0 after a failed minimization)
};
using PassCallback = std::function<void(const PassReport&)>;

/// p in P/P_o. The state is left at the equilibrium (or wherever the solver stopped). on_pass
/// hears every pass of the implicit solvers (the explicit stepper has none).
StepReport equilibrate(State& state, const Model& model, double p, const Scene::Solver& solver,
                       const ProgressCallback& progress = {}, const PassCallback& on_pass = {});

}  // namespace oedo
