#pragma once
// Rotations as rotation vectors about the current orientation: q' = exp(theta) q. At theta = 0
// the derivative of a rotated offset s is -[s]x, which is how every term turns forces into torques.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace oedo {

inline Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

/// The unit quaternion of the rotation vector theta (angle |theta| about theta / |theta|).
inline Eigen::Quaterniond rotation_from_vector(const Eigen::Vector3d& theta) {
  const double angle = theta.norm();
  // sin(x/2)/x by its series below 1e-4, where the direct quotient loses digits.
  const double half_sinc = angle < 1e-4 ? 0.5 - angle * angle / 48.0 : std::sin(0.5 * angle) / angle;
  Eigen::Quaterniond q(std::cos(0.5 * angle), half_sinc * theta.x(), half_sinc * theta.y(),
                       half_sinc * theta.z());
  return q.normalized();
}

/// Left Jacobian of SO(3): exp(theta + d) = exp(J_l(theta) d) exp(theta) to first order in d.
/// Chains torques at the rotated state back to a solver's rotation-vector variables.
inline Eigen::Matrix3d left_jacobian(const Eigen::Vector3d& theta) {
  const double angle = theta.norm();
  const Eigen::Matrix3d k = skew(theta);
  if (angle < 1e-5) return Eigen::Matrix3d::Identity() + 0.5 * k + k * k / 6.0;
  const double a2 = angle * angle;
  return Eigen::Matrix3d::Identity() + (1.0 - std::cos(angle)) / a2 * k +
         (angle - std::sin(angle)) / (a2 * angle) * k * k;
}

}  // namespace oedo
