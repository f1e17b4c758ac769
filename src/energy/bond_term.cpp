// Springs between bonded pins (paper Sec. II C): e = k (l - l_o)^2 / 2 of the pin-to-pin vector.
// The ~50 bonds between two touching spheres share one stencil, so their local derivatives are
// summed first and scattered once per bonded pair: 50x fewer Hessian triplets.
#include <algorithm>
#include <array>
#include <numeric>
#include <tuple>

#include "oedo/energy/pair_stencil.hpp"
#include "oedo/energy/terms.hpp"

namespace oedo {

double add_bond_energy(const State& state, const DofMap& dofs, const Model& model, Assembly& out) {
  const auto& bonds = state.bonds.bonds();
  std::vector<int> order(bonds.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int u, int v) {
    return std::tie(bonds[u].i, bonds[u].j) < std::tie(bonds[v].i, bonds[v].j);
  });

  double total = 0.0;
  PairVector grad, pair_grad = PairVector::Zero();
  PairMatrix hess, pair_hess = PairMatrix::Zero();
  auto scatter_pair = [&](const Bond& bond) {
    std::array<int, 13> index;
    for (int c = 0; c < 3; ++c) {
      index[c] = dofs.translation[bond.i] + c;
      index[3 + c] = dofs.translation[bond.j] + c;
      index[6 + c] = dofs.rotation[bond.i] + c;
      index[9 + c] = dofs.rotation[bond.j] + c;
    }
    index[12] = dofs.box_strain;
    out.scatter(index, pair_grad, pair_hess);
    pair_grad.setZero();
    pair_hess.setZero();
  };

  for (std::size_t n = 0; n < order.size(); ++n) {
    const Bond& bond = bonds[order[n]];
    PairGeometry geo;
    geo.c = state.separation(bond);
    geo.s_i = state.pin_offset(bond.i, bond.p, model.a);
    geo.s_j = state.pin_offset(bond.j, bond.q, model.a);
    geo.rotations = true;
    geo.strain = dofs.box_mode;
    const Eigen::Vector3d b = geo.c + geo.s_j - geo.s_i;
    const double l = b.norm(), stretch = l - model.l_o;
    total += 0.5 * model.k * stretch * stretch;
    if (out.need == Need::value) continue;

    const Eigen::Vector3d unit = b / l;
    const Eigen::Vector3d g = model.k * stretch * unit;
    const Eigen::Matrix3d nn = unit * unit.transpose();
    const Eigen::Matrix3d h = model.k * (nn + (1.0 - model.l_o / l) * (Eigen::Matrix3d::Identity() - nn));
    pair_chain_rule(geo, g, h, grad, hess);
    pair_grad += grad;
    if (out.need == Need::hessian) pair_hess += hess;

    const bool last_of_pair = n + 1 == order.size() || bonds[order[n + 1]].i != bond.i ||
                              bonds[order[n + 1]].j != bond.j;
    if (last_of_pair) scatter_pair(bond);
  }
  return total;
}

}  // namespace oedo
