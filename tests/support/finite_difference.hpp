#pragma once
// Central finite differences over the tangent space of a State, shared by the derivative tests.
// The gradient is checked against differences of the energy; the Hessian against differences of
// the analytic gradient (chained back to the global variables: a perturbed state's gradient lives
// in its own tangent frame). Each check sweeps the step so that the error is seen to fall as h^2.
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <functional>
#include <vector>

#include "oedo/energy/assembly.hpp"
#include "oedo/energy/dof_map.hpp"
#include "oedo/energy/rotation.hpp"

namespace oedo::testing {

struct Derivatives {
  double value = 0.0;
  Eigen::VectorXd gradient;
  Eigen::MatrixXd hessian;
};

/// Evaluates one energy (a term or the whole enthalpy) into an Assembly; returns its value.
using EnergyFunction = std::function<double(const State&, Assembly&)>;

inline Derivatives evaluate(const EnergyFunction& f, const State& s, const DofMap& dofs, Need need) {
  Assembly out(dofs.size, need);
  Derivatives d;
  d.value = f(s, out);
  if (need != Need::value) d.gradient = out.gradient;
  if (need == Need::hessian) {
    Eigen::SparseMatrix<double> upper(dofs.size, dofs.size);
    upper.setFromTriplets(out.triplets.begin(), out.triplets.end());
    d.hessian = Eigen::MatrixXd(Eigen::SparseMatrix<double>(upper.selfadjointView<Eigen::Upper>()));
  }
  return d;
}

inline State perturbed(const State& s, const DofMap& dofs, int k, double h) {
  State t = s;
  Eigen::VectorXd step = Eigen::VectorXd::Zero(dofs.size);
  step[k] = h;
  apply_step(t, dofs, step);
  return t;
}

/// Gradient of f(global variables) at the perturbation h e_k, from the local gradient there.
inline Eigen::VectorXd global_gradient(const EnergyFunction& f, const State& s, const DofMap& dofs, int k,
                                       double h) {
  Eigen::VectorXd step = Eigen::VectorXd::Zero(dofs.size);
  step[k] = h;
  State t = s;
  apply_step(t, dofs, step);
  Eigen::VectorXd g = evaluate(f, t, dofs, Need::gradient).gradient;
  // x = D(eps) (x0 + y): dE/dy = D dE/dx.
  if (dofs.box_strain >= 0) {
    const double stretch = std::exp(step[dofs.box_strain]);
    const int first = dofs.box_mode == BoxMode::iso ? 0 : 2;
    for (int i : dofs.translation)
      for (int c = first; c < 3; ++c) g[i + c] *= stretch;
  }
  for (int r : dofs.rotation)
    if (r >= 0) g.segment<3>(r) = left_jacobian(step.segment<3>(r)).transpose() * g.segment<3>(r);
  return g;
}

struct SweepResult {
  std::vector<double> steps;
  std::vector<double> error;  ///< max abs error over all components, per step
  double scale = 0.0;         ///< max abs of the analytic quantity (must be nonzero)
  double best() const {
    double b = error.empty() ? 0.0 : error[0];
    for (double e : error) b = std::min(b, e);
    return b;
  }
};

inline SweepResult sweep_gradient(const EnergyFunction& f, const State& s, const DofMap& dofs,
                                  const std::vector<double>& steps) {
  SweepResult r;
  r.steps = steps;
  const Eigen::VectorXd g = evaluate(f, s, dofs, Need::gradient).gradient;
  r.scale = g.cwiseAbs().maxCoeff();
  for (double h : steps) {
    double worst = 0.0;
    for (int k = 0; k < dofs.size; ++k) {
      const double plus = evaluate(f, perturbed(s, dofs, k, h), dofs, Need::value).value;
      const double minus = evaluate(f, perturbed(s, dofs, k, -h), dofs, Need::value).value;
      worst = std::max(worst, std::abs((plus - minus) / (2 * h) - g[k]));
    }
    r.error.push_back(worst);
  }
  return r;
}

inline SweepResult sweep_hessian(const EnergyFunction& f, const State& s, const DofMap& dofs,
                                 const std::vector<double>& steps) {
  SweepResult r;
  r.steps = steps;
  const Eigen::MatrixXd hess = evaluate(f, s, dofs, Need::hessian).hessian;
  r.scale = hess.cwiseAbs().maxCoeff();
  for (double h : steps) {
    double worst = 0.0;
    for (int k = 0; k < dofs.size; ++k) {
      const Eigen::VectorXd column =
          (global_gradient(f, s, dofs, k, h) - global_gradient(f, s, dofs, k, -h)) / (2 * h);
      worst = std::max(worst, (column - hess.col(k)).cwiseAbs().maxCoeff());
    }
    r.error.push_back(worst);
  }
  return r;
}

}  // namespace oedo::testing
