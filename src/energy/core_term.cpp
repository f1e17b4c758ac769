// Soft core between overlapping spheres (paper Sec. II D), pairs found by a cell list.
#include <array>
#include <cmath>

#include "oedo/energy/core_law.hpp"
#include "oedo/energy/pair_stencil.hpp"
#include "oedo/energy/terms.hpp"
#include "oedo/model/cell_list.hpp"

namespace oedo {

CoreResult add_core_energy(const State& state, const DofMap& dofs, const Model& model, Assembly& out) {
  CoreResult result;
  const double contact = 2.0 * model.a;
  PairVector grad;
  PairMatrix hess;
  CellList cells(state.box, state.position, contact);
  cells.for_each_pair([&](int i, int j, const Eigen::Vector3d& c) {
    const double r = c.norm(), delta = contact - r;
    const ScalarLaw law = core_law(delta, model);
    result.energy += law.value;
    result.max_overlap = std::max(result.max_overlap, delta);
    ++result.contacts;
    if (out.need == Need::value || !std::isfinite(law.value)) return;

    // e(r) = psi(2a - r): de/dr = -psi', d2e/dr2 = psi''.
    const Eigen::Vector3d n = c / r;
    const Eigen::Matrix3d nn = n * n.transpose();
    const Eigen::Vector3d g = -law.d1 * n;
    const Eigen::Matrix3d h = law.d2 * nn - law.d1 / r * (Eigen::Matrix3d::Identity() - nn);
    PairGeometry geo;
    geo.c = c;
    geo.strain = dofs.box_mode;
    pair_chain_rule(geo, g, h, grad, hess);

    std::array<int, 13> index;
    index.fill(-1);
    for (int k = 0; k < 3; ++k) {
      index[k] = dofs.translation[i] + k;
      index[3 + k] = dofs.translation[j] + k;
    }
    index[12] = dofs.box_strain;
    out.scatter(index, grad, hess);
  });
  return result;
}

}  // namespace oedo
