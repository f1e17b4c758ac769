#pragma once
// Local derivatives of an energy e(b) of one pair vector b = D(eps) c + R_j s_j - R_i s_i over the
// stencil [x_i, x_j, theta_i, theta_j, eps] (13 variables), at zero perturbation. c is the
// minimum-image centre separation, s the world pin offsets (zero for central pair forces), eps the
// box log-strain. The caller gives de/db and d2e/db2; this applies the chain rule, including the
// curvature of the rotations and of the strain.
#include <Eigen/Core>

#include "oedo/energy/rotation.hpp"
#include "oedo/scene/scene.hpp"

namespace oedo {

using PairVector = Eigen::Matrix<double, 13, 1>;
using PairMatrix = Eigen::Matrix<double, 13, 13>;

struct PairGeometry {
  Eigen::Vector3d c;                               ///< centre separation x_j - x_i (minimum image)
  Eigen::Vector3d s_i = Eigen::Vector3d::Zero();   ///< pin offset on i (world)
  Eigen::Vector3d s_j = Eigen::Vector3d::Zero();
  bool rotations = false;
  BoxMode strain = BoxMode::fixed;
};

/// E = d(strained vector)/d eps: the identity (iso) or e_z e_z^T (z).
inline Eigen::Matrix3d strain_generator(BoxMode mode) {
  if (mode == BoxMode::iso) return Eigen::Matrix3d::Identity();
  Eigen::Matrix3d e = Eigen::Matrix3d::Zero();
  if (mode == BoxMode::z) e(2, 2) = 1.0;
  return e;
}

inline void pair_chain_rule(const PairGeometry& geo, const Eigen::Vector3d& g, const Eigen::Matrix3d& h,
                            PairVector& grad, PairMatrix& hess) {
  Eigen::Matrix<double, 3, 13> jac = Eigen::Matrix<double, 3, 13>::Zero();
  jac.block<3, 3>(0, 0) = -Eigen::Matrix3d::Identity();
  jac.block<3, 3>(0, 3) = Eigen::Matrix3d::Identity();
  if (geo.rotations) {
    jac.block<3, 3>(0, 6) = skew(geo.s_i);
    jac.block<3, 3>(0, 9) = -skew(geo.s_j);
  }
  const Eigen::Matrix3d e = strain_generator(geo.strain);
  jac.col(12) = e * geo.c;

  grad = jac.transpose() * g;
  hess = jac.transpose() * h * jac;
  if (geo.rotations) {
    auto rotation_curvature = [&](const Eigen::Vector3d& s) {
      return Eigen::Matrix3d(0.5 * (s * g.transpose() + g * s.transpose()) -
                             g.dot(s) * Eigen::Matrix3d::Identity());
    };
    hess.block<3, 3>(6, 6) -= rotation_curvature(geo.s_i);
    hess.block<3, 3>(9, 9) += rotation_curvature(geo.s_j);
  }
  if (geo.strain != BoxMode::fixed) {
    const Eigen::Vector3d eg = e * g;
    hess(12, 12) += g.dot(e * geo.c);
    hess.block<3, 1>(3, 12) += eg;
    hess.block<1, 3>(12, 3) += eg.transpose();
    hess.block<3, 1>(0, 12) -= eg;
    hess.block<1, 3>(12, 0) -= eg.transpose();
  }
}

}  // namespace oedo
