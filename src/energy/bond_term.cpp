// Springs between bonded pins (paper Sec. II C): e = k (l - l_o)^2 / 2 of the pin-to-pin vector
// b = c + s_j - s_i. The ~50 bonds between two touching spheres share one stencil, so they are
// grouped by pair (bond_groups.hpp, kept across evaluations), their derivatives summed as 3x3
// blocks and scattered once per pair: 50x fewer Hessian triplets, and no 13x13 product per bond.
//
// With A = skew(s_i), B = -skew(s_j), w = E c (E the strain generator), the Jacobian of b over
// [x_i, x_j, theta_i, theta_j, eps] is [-I, I, A, B, w] (pair_stencil.hpp); c and w are the same for
// every bond of a pair, so J^T h J needs only the sums of h, h A, h B, A^T h A, A^T h B, B^T h B.
#include <array>
#include <vector>

#include "oedo/energy/bond_groups.hpp"
#include "oedo/energy/chunks.hpp"
#include "oedo/energy/compensated_sum.hpp"
#include "oedo/energy/pair_stencil.hpp"
#include "oedo/energy/rotation.hpp"
#include "oedo/energy/terms.hpp"

namespace oedo {

namespace {

/// The derivative sums of the bonds of one pair. A bond's Hessian in b is h = alpha I + beta u u^T
/// (u = b / l, alpha = k (1 - l_o / l), beta = k l_o / l), so every block of J^T h J is a sum of
/// alpha-weighted products of the pin offsets and beta-weighted outer products of u, v = A^T u and
/// w = B^T u: rank-one updates instead of five 3x3 matrix products per bond (2.5x fewer flops).
struct PairSums {
  Eigen::Vector3d g = Eigen::Vector3d::Zero();  ///< sum of de/db
  Eigen::Vector3d g_rot_i = Eigen::Vector3d::Zero(), g_rot_j = Eigen::Vector3d::Zero();  ///< A^T g, B^T g
  // alpha parts: sum alpha, alpha s_i, alpha s_j, alpha |s_i|^2, alpha |s_j|^2, alpha s_i.s_j,
  // alpha s_i s_i^T, alpha s_j s_j^T, alpha s_j s_i^T.
  double alpha = 0.0, alpha_ii = 0.0, alpha_jj = 0.0, alpha_ij = 0.0;
  Eigen::Vector3d alpha_i = Eigen::Vector3d::Zero(), alpha_j = Eigen::Vector3d::Zero();
  Eigen::Matrix3d s_ii = Eigen::Matrix3d::Zero(), s_jj = Eigen::Matrix3d::Zero(), s_ji = Eigen::Matrix3d::Zero();
  // beta parts: sum beta u u^T, u v^T, u w^T, v v^T, v w^T, w w^T.
  Eigen::Matrix3d uu = Eigen::Matrix3d::Zero(), uv = Eigen::Matrix3d::Zero(), uw = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d vv = Eigen::Matrix3d::Zero(), vw = Eigen::Matrix3d::Zero(), ww = Eigen::Matrix3d::Zero();
  // The second derivative of R s along the rotation, contracted with g (pair_stencil.hpp):
  // sym(s g^T) - (g.s) I, summed as sum s g^T and sum g.s.
  Eigen::Matrix3d sg_i = Eigen::Matrix3d::Zero(), sg_j = Eigen::Matrix3d::Zero();
  double gs_i = 0.0, gs_j = 0.0;

  void add(const Eigen::Vector3d& s_i, const Eigen::Vector3d& s_j, const Eigen::Vector3d& u, double force,
           double a, double b, bool hessian) {
    const Eigen::Vector3d gb = force * u;
    g += gb;
    g_rot_i += gb.cross(s_i);  // A^T gb, A = skew(s_i)
    g_rot_j += s_j.cross(gb);  // B^T gb, B = -skew(s_j)
    if (!hessian) return;
    const Eigen::Vector3d v = u.cross(s_i), w = s_j.cross(u);
    const Eigen::Vector3d as_i = a * s_i, as_j = a * s_j, bu = b * u, bv = b * v;
    alpha += a;
    alpha_i += as_i;
    alpha_j += as_j;
    alpha_ii += as_i.dot(s_i);
    alpha_jj += as_j.dot(s_j);
    alpha_ij += as_i.dot(s_j);
    s_ii.noalias() += as_i * s_i.transpose();
    s_jj.noalias() += as_j * s_j.transpose();
    s_ji.noalias() += as_j * s_i.transpose();
    uu.noalias() += bu * u.transpose();
    uv.noalias() += bu * v.transpose();
    uw.noalias() += bu * w.transpose();
    vv.noalias() += bv * v.transpose();
    vw.noalias() += bv * w.transpose();
    ww.noalias() += (b * w) * w.transpose();
    sg_i.noalias() += s_i * gb.transpose();
    sg_j.noalias() += s_j * gb.transpose();
    gs_i += gb.dot(s_i);
    gs_j += gb.dot(s_j);
  }

  /// The 13-variable gradient and Hessian of the pair, as pair_chain_rule would give summed over bonds.
  void expand(const Eigen::Vector3d& c, BoxMode strain, bool hessian, PairVector& grad, PairMatrix& hess) const {
    const Eigen::Matrix3d e = strain_generator(strain);
    const Eigen::Vector3d w = e * c;
    grad << -g, g, g_rot_i, g_rot_j, w.dot(g);
    if (!hessian) return;
    const Eigen::Matrix3d id = Eigen::Matrix3d::Identity();
    const Eigen::Matrix3d h = alpha * id + uu, hA = skew(alpha_i) + uv, hB = uw - skew(alpha_j);
    const Eigen::Matrix3d AhA = alpha_ii * id - s_ii + vv, AhB = s_ji - alpha_ij * id + vw;
    const Eigen::Matrix3d BhB = alpha_jj * id - s_jj + ww;
    const Eigen::Matrix3d curvature_i = 0.5 * (sg_i + sg_i.transpose()) - gs_i * id;
    const Eigen::Matrix3d curvature_j = 0.5 * (sg_j + sg_j.transpose()) - gs_j * id;
    hess.setZero();
    hess.block<3, 3>(0, 0) = h;
    hess.block<3, 3>(3, 3) = h;
    hess.block<3, 3>(0, 3) = -h;
    hess.block<3, 3>(0, 6) = -hA;
    hess.block<3, 3>(3, 6) = hA;
    hess.block<3, 3>(0, 9) = -hB;
    hess.block<3, 3>(3, 9) = hB;
    hess.block<3, 3>(6, 6) = AhA - curvature_i;
    hess.block<3, 3>(6, 9) = AhB;
    hess.block<3, 3>(9, 9) = BhB + curvature_j;
    if (strain != BoxMode::fixed) {
      const Eigen::Vector3d hw = h * w, eg = e * g;
      hess.block<3, 1>(0, 12) = -hw - eg;
      hess.block<3, 1>(3, 12) = hw + eg;
      hess.block<3, 1>(6, 12) = hA.transpose() * w;
      hess.block<3, 1>(9, 12) = hB.transpose() * w;
      hess(12, 12) = w.dot(hw) + g.dot(w);
    }
    // Lower triangle from the upper one.
    hess.triangularView<Eigen::StrictlyLower>() = hess.transpose();
  }
};

}  // namespace

double add_bond_energy(const State& state, const DofMap& dofs, const Model& model, Assembly& out, int threads,
                       BondGroups* groups) {
  BondGroups local;
  BondGroups& grouped = groups ? *groups : local;
  grouped.update(state);
  const auto& pairs = grouped.pairs();
  const auto& pins = grouped.pins();
  const bool hessian = out.need == Need::hessian;
  // A scene without bonds (frictionless spheres) would still pay the rotation matrices below:
  // 1.2 % of an L-BFGS run on the peer problem.
  if (pairs.empty()) return 0.0;

  // Rotation matrices once per sphere instead of two quaternion products per bond.
  std::vector<Eigen::Matrix3d> rotation(state.size());
  for (int s = 0; s < state.size(); ++s) rotation[s] = state.orientation[s].toRotationMatrix();

  auto chunk = [&](std::size_t begin, std::size_t end, Assembly& into, CompensatedSum& total) {
    PairVector grad;
    PairMatrix hess;
    for (std::size_t n = begin; n < end; ++n) {
      const BondGroups::Pair& pair = pairs[n];
      const Eigen::Vector3d c = state.separation(pair.i, pair.j, pair.image);
      PairSums sums;
      for (int u = pair.begin; u < pair.end; ++u) {
        const Eigen::Vector3d s_i = model.a * (rotation[pair.i] * pins[u].u_i);
        const Eigen::Vector3d s_j = model.a * (rotation[pair.j] * pins[u].u_j);
        const Eigen::Vector3d b = c + s_j - s_i;
        const double l = b.norm(), stretch = l - model.l_o;
        total.add(0.5 * model.k * stretch * stretch);
        if (into.need == Need::value) continue;
        const double ratio = model.l_o / l;
        sums.add(s_i, s_j, b / l, model.k * stretch, model.k * (1.0 - ratio), model.k * ratio, hessian);
      }
      if (into.need == Need::value) continue;
      sums.expand(c, dofs.box_mode, hessian, grad, hess);
      std::array<int, 13> index;
      for (int k = 0; k < 3; ++k) {
        index[k] = dofs.translation[pair.i] + k;
        index[3 + k] = dofs.translation[pair.j] + k;
        index[6 + k] = dofs.rotation[pair.i] + k;
        index[9 + k] = dofs.rotation[pair.j] + k;
      }
      index[12] = dofs.box_strain;
      into.scatter(index, grad, hess);
    }
  };
  CompensatedSum total;
  auto any_cut = [](std::size_t k) { return k; };  // a chunk may start at any pair
  for (const CompensatedSum& part : run_in_chunks<CompensatedSum>(threads, pairs.size(), out, any_cut, chunk))
    total.add(part);
  return total.value();
}

}  // namespace oedo
