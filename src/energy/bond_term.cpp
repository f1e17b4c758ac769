// Springs between bonded pins (paper Sec. II C): e = k (l - l_o)^2 / 2 of the pin-to-pin vector.
#include <array>

#include "oedo/energy/pair_stencil.hpp"
#include "oedo/energy/terms.hpp"

namespace oedo {

double add_bond_energy(const State& state, const DofMap& dofs, const Model& model, Assembly& out) {
  double total = 0.0;
  PairVector grad;
  PairMatrix hess;
  for (const Bond& bond : state.bonds.bonds()) {
    PairGeometry geo;
    geo.c = state.box.minimum_image(state.position[bond.j] - state.position[bond.i]);
    geo.s_i = state.pin_offset(bond.i, bond.p, model.a);
    geo.s_j = state.pin_offset(bond.j, bond.q, model.a);
    geo.rotations = true;
    geo.strain = dofs.box_mode;
    const Eigen::Vector3d b = geo.c + geo.s_j - geo.s_i;
    const double l = b.norm(), stretch = l - model.l_o;
    total += 0.5 * model.k * stretch * stretch;
    if (out.need == Need::value) continue;

    const Eigen::Vector3d n = b / l;
    const Eigen::Vector3d g = model.k * stretch * n;
    const Eigen::Matrix3d nn = n * n.transpose();
    const Eigen::Matrix3d h =
        model.k * (nn + (1.0 - model.l_o / l) * (Eigen::Matrix3d::Identity() - nn));
    pair_chain_rule(geo, g, h, grad, hess);

    std::array<int, 13> index;
    for (int c = 0; c < 3; ++c) {
      index[c] = dofs.translation[bond.i] + c;
      index[3 + c] = dofs.translation[bond.j] + c;
      index[6 + c] = dofs.rotation[bond.i] + c;
      index[9 + c] = dofs.rotation[bond.j] + c;
    }
    index[12] = dofs.box_strain;
    out.scatter(index, grad, hess);
  }
  return total;
}

}  // namespace oedo
