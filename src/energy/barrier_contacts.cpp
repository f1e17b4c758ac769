// The contacts pressed into the hard-limit barrier (enthalpy.hpp), with the gradient of their
// overlap: what a primal-dual treatment of the barrier needs beyond the enthalpy's own Hessian.
#include "oedo/energy/core_law.hpp"
#include "oedo/energy/enthalpy.hpp"
#include "oedo/energy/pair_stencil.hpp"

namespace oedo {
namespace {

void add_term(BarrierContact& c, int dof, double weight) {
  if (dof < 0 || weight == 0.0) return;
  c.dof[c.terms] = dof;
  c.weight[c.terms] = weight;
  ++c.terms;
}

}  // namespace

std::vector<BarrierContact> Enthalpy::barrier_contacts(const State& state, const DofMap& dofs) const {
  std::vector<BarrierContact> out;
  if (!model_.hard_limit) return out;
  const long long n = state.size();
  const double reach = 2.0 * model_.a - model_.barrier_onset;
  const Eigen::Matrix3d strain = strain_generator(dofs.box_mode);
  const MinimumImage image(state.box);
  auto barrier = [&](long long key, double overlap) {
    const ScalarLaw law = barrier_law(overlap, model_);
    BarrierContact c;
    c.key = key;
    c.overlap = overlap;
    c.gap = model_.delta_max - overlap;
    c.force = law.d1;
    c.curvature = law.d2;
    return c;
  };
  for (const CandidatePair& pair : contacts_.candidates(state)) {
    const int i = pair.i, j = pair.j;
    const Eigen::Vector3d d = pair.separation(image, state.position.data());
    if (!(d.squaredNorm() < reach * reach)) continue;
    const double r = d.norm();
    BarrierContact c = barrier(i * (n + 2) + j, 2.0 * model_.a - r);
    // overlap = 2a - |d|, d = x_j - x_i (+ the strain's eps E d)
    const Eigen::Vector3d u = d / r;
    for (int k = 0; k < 3; ++k) {
      add_term(c, dofs.translation[i] + k, u[k]);
      add_term(c, dofs.translation[j] + k, -u[k]);
    }
    add_term(c, dofs.box_strain, -u.dot(strain * d));
    out.push_back(c);
  }
  if (!state.has_walls) return out;
  for (int i = 0; i < state.size(); ++i) {
    const double z = state.position[i].z();
    const double bottom = model_.a - (z - state.walls.bottom), top = model_.a - (state.walls.top - z);
    if (bottom > model_.barrier_onset) {
      BarrierContact c = barrier(i * (n + 2) + n, bottom);
      add_term(c, dofs.translation[i] + 2, -1.0);
      add_term(c, dofs.wall_bottom, 1.0);
      out.push_back(c);
    }
    if (top > model_.barrier_onset) {
      BarrierContact c = barrier(i * (n + 2) + n + 1, top);
      add_term(c, dofs.translation[i] + 2, 1.0);
      add_term(c, dofs.wall_top, -1.0);
      out.push_back(c);
    }
  }
  return out;
}

}  // namespace oedo
