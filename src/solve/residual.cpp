#include "oedo/solve/residual.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace oedo {

const char* to_string(Termination t) {
  switch (t) {
    case Termination::converged: return "converged";
    case Termination::max_iterations: return "max_iterations";
    case Termination::stalled: return "stalled";
    case Termination::failure: return "failure";
  }
  return "unknown";
}

ResidualScales residual_scales(const State& state, const Model& model, double pressure) {
  const double load = std::numbers::pi * model.a * model.a * pressure;
  ResidualScales s;
  // At zero pressure there is no load scale; the force of one spring stretched by l_o stands in.
  s.sphere = load > 0.0 ? load : model.k * model.l_o;
  s.wall = pressure > 0.0 ? pressure * state.box.area() : s.sphere;
  s.box = pressure > 0.0 ? pressure * state.box.length.prod() : s.sphere;
  s.lever = model.a;
  return s;
}

Eigen::VectorXd relative_gradient(const Eigen::VectorXd& gradient, const DofMap& dofs,
                                  const ResidualScales& scales) {
  Eigen::VectorXd r = gradient / scales.sphere;
  for (int rot : dofs.rotation)
    if (rot >= 0) r.segment<3>(rot) /= scales.lever;
  if (dofs.wall_bottom >= 0) r[dofs.wall_bottom] = gradient[dofs.wall_bottom] / scales.wall;
  if (dofs.wall_top >= 0) r[dofs.wall_top] = gradient[dofs.wall_top] / scales.wall;
  if (dofs.box_strain >= 0) r[dofs.box_strain] = gradient[dofs.box_strain] / scales.box;
  return r;
}

namespace {

double relative_to_scales(double force_max, double torque_max, double wall_max, double box,
                          const ResidualScales& scales) {
  return std::max({force_max / scales.sphere, torque_max / (scales.lever * scales.sphere), wall_max / scales.wall,
                   box / scales.box});
}

}  // namespace

Residual measure_residual(const Eigen::VectorXd& gradient, const DofMap& dofs, const ResidualScales& scales) {
  Residual r;
  double f2 = 0.0, t2 = 0.0;
  int rotating = 0;
  for (std::size_t i = 0; i < dofs.translation.size(); ++i) {
    const double f = gradient.segment<3>(dofs.translation[i]).norm();
    r.force_max = std::max(r.force_max, f);
    f2 += f * f;
    if (dofs.rotation[i] >= 0) {
      const double t = gradient.segment<3>(dofs.rotation[i]).norm();
      r.torque_max = std::max(r.torque_max, t);
      t2 += t * t;
      ++rotating;
    }
  }
  const auto n = static_cast<double>(dofs.translation.size());
  r.force_rms = n > 0 ? std::sqrt(f2 / n) : 0.0;
  r.torque_rms = rotating > 0 ? std::sqrt(t2 / rotating) : 0.0;
  if (dofs.wall_bottom >= 0)
    r.wall_max = std::max(std::abs(gradient[dofs.wall_bottom]), std::abs(gradient[dofs.wall_top]));
  if (dofs.box_strain >= 0) r.box = std::abs(gradient[dofs.box_strain]);
  r.relative = relative_to_scales(r.force_max, r.torque_max, r.wall_max, r.box, scales);
  r.relative_rms = relative_residual(gradient, dofs, scales, ResidualNorm::rms);
  return r;
}

double relative_residual(const Eigen::VectorXd& gradient, const DofMap& dofs, const ResidualScales& scales,
                         ResidualNorm norm) {
  // max_i sqrt(s_i) = sqrt(max_i s_i): the root is correctly rounded, hence monotonic. The rms sums
  // the squared norms themselves, not the squares of rounded roots (force_rms's), so that the stop
  // rule and the report read the same number.
  const bool rms = norm == ResidualNorm::rms;
  double f2 = 0.0, t2 = 0.0, wall = 0.0, box = 0.0;
  int rotating = 0;
  for (std::size_t i = 0; i < dofs.translation.size(); ++i) {
    const double f = gradient.segment<3>(dofs.translation[i]).squaredNorm();
    f2 = rms ? f2 + f : std::max(f2, f);
    if (dofs.rotation[i] >= 0) {
      const double t = gradient.segment<3>(dofs.rotation[i]).squaredNorm();
      t2 = rms ? t2 + t : std::max(t2, t);
      ++rotating;
    }
  }
  if (rms) {
    if (!dofs.translation.empty()) f2 /= static_cast<double>(dofs.translation.size());
    if (rotating > 0) t2 /= rotating;
  }
  if (dofs.wall_bottom >= 0)
    wall = std::max(std::abs(gradient[dofs.wall_bottom]), std::abs(gradient[dofs.wall_top]));
  if (dofs.box_strain >= 0) box = std::abs(gradient[dofs.box_strain]);
  return relative_to_scales(std::sqrt(f2), std::sqrt(t2), wall, box, scales);
}

}  // namespace oedo
