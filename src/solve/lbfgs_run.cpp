#include "lbfgs_run.hpp"

#include <algorithm>
#include <cmath>
#include <exception>

#include "oedo/energy/core_law.hpp"

namespace oedo::detail {
namespace {

// Above PLIS's internal ceiling maxf = 1e20, where its line search switches to bisection: an
// infeasible trial makes it halve the step instead of extrapolating from a meaningless value.
// LBFGSpp's backtracking halves a step whose value exceeds the sufficient decrease, as this does.
constexpr double kInfeasibleValue = 1e30;

}  // namespace

double lbfgs_stiffness_at(double short_of_barrier, double max_overlap, const Model& model) {
  return std::max(short_of_barrier, core_law(max_overlap, model).d2);
}

double LbfgsRun::evaluate(unsigned n, const double* x, double* grad) {
  auto refuse = [&] {
    if (grad) std::fill(grad, grad + n, 0.0);
    return kInfeasibleValue;
  };
  auto stop = [&] { stop_requested = true; };
  // After our stop request PLIS still finishes its line search: answer without evaluating.
  if (stop_requested) return refuse();
  if (evaluations >= max_evaluations) {
    stop();
    return refuse();
  }
  const Eigen::Map<const Eigen::VectorXd> u(x, n);
  LbfgsObjective::Point p;
  try {
    p = objective->evaluate(u);
  } catch (const std::exception& e) {
    // Exceptions must not cross NLopt's C frames.
    error = e.what();
    stop();
    return refuse();
  }
  ++evaluations;
  if (!p.feasible) {
    ++infeasible;
    return refuse();
  }
  if (!p.gradient.allFinite()) {
    nonfinite = true;
    stop();
    return refuse();
  }

  double value = 0.0;
  if (have_base) {
    const double raw = objective->value(p.energy, base_energy);
    value = base_value + raw;
    const double floor = objective->energy_scale() * 1e-9 * std::max(p.energy_terms, base_terms);
    if (options->gradient_differences && std::abs(raw) <= floor) {
      value = base_value + 0.5 * (base_gradient + p.gradient).dot(u - base_u);
      ++gradient_differences;
    }
  }
  const bool lowers = !have_base || value < base_value;
  if (!have_base || p.relative_residual < lowest_residual) {
    lowest_residual = p.relative_residual;
    stale = 0;
  } else if (lowers) {
    stale = 0;
  } else if (++stale >= kStaleEvaluations) {
    went_stale = true;
    stop();
  }
  if (lowers) {
    have_base = true;
    base_u = u;
    base_value = value;
    base_energy = p.energy;
    base_terms = p.energy_terms;
    ++lowered;
    if (lbfgs_stiffness_at(short_of_barrier, p.max_overlap, objective->model()) < rescale_below) {
      rescale = true;
      stop();
    }
    if (refresh_after > 0 && lowered > refresh_after) {
      refresh = true;
      stop();
    }
    // A run's first evaluation is its start, not an iteration (see summary.iterations).
    if (options->on_lower && lowered > 1) options->on_lower(p.relative_residual);
  }
  if (p.relative_residual <= options->tolerance) {
    converged = true;
    converged_u = u;
    stop();
  }
  if (grad) std::copy(p.gradient.data(), p.gradient.data() + n, grad);
  if (lowers) base_gradient = std::move(p.gradient);  // a move, not a copy: p ends here
  return value;
}

}  // namespace oedo::detail
