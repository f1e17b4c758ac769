#include "oedo/energy/enthalpy.hpp"

#include <cmath>

#include "oedo/energy/terms.hpp"

namespace oedo {

Eigen::SparseMatrix<double> Evaluation::hessian(int n_dofs) const {
  Eigen::SparseMatrix<double> upper(n_dofs, n_dofs);
  upper.setFromTriplets(triplets.begin(), triplets.end());
  return upper.selfadjointView<Eigen::Upper>();
}

void Enthalpy::recycle(Evaluation&& done) const {
  if (done.triplets.capacity() > spare_triplets_.capacity()) spare_triplets_ = std::move(done.triplets);
}

Evaluation Enthalpy::evaluate(const State& state, const DofMap& dofs, Need need) const {
  Evaluation ev;
  // Below twice the reach of the neighbour searches the minimum image is not unique: outside the
  // model, like an overlap past the hard limit (and the cell lists would refuse the box).
  if (!model_.box_in_domain(state.box)) {
    ev.feasible = false;
    return ev;
  }
  Assembly out(dofs.size, need);
  if (need == Need::hessian) {
    out.triplets = std::move(spare_triplets_);
    out.triplets.clear();
    out.triplets.reserve(expected_triplets_ + expected_triplets_ / 8);
  }
  // A value alone (a trial step) looks at the hard limit first: past it the other terms are not
  // needed, and many trials are past it (1635 of the 7429 evaluations of the main job's 59 first
  // passes, 487 of 1104 in the dearest; bench/README.md, session 29). The parts are separate sums, so the order
  // changes no bits; with derivatives the terms keep their order, which the gradient's sums follow.
  const bool limit_first = need == Need::value;
  if (!limit_first) ev.energy.bonds = add_bond_energy(state, dofs, model_, out, threads_, &bond_groups_);
  const std::vector<CandidatePair>& candidates = contacts_.candidates(state);
  // Either loop gives the same bits, so the choice, made from the last evaluation, leaves the
  // evaluation a function of the state alone.
  const CoreResult core = add_core_energy(state, dofs, model_, out, &candidates, threads_,
                                          core_loop_for(candidates.size(), touching_));
  touching_ = core.contacts;
  const CoreResult walls = add_wall_energy(state, dofs, model_, out);
  ev.energy.core = core.energy;
  ev.energy.walls = walls.energy;
  ev.max_overlap = std::max(core.max_overlap, walls.max_overlap);
  ev.contacts = core.contacts;
  ev.wall_contacts = walls.contacts;
  ev.feasible = std::isfinite(ev.energy.core) && std::isfinite(ev.energy.walls);
  if (limit_first && !ev.feasible) return ev;
  if (limit_first) ev.energy.bonds = add_bond_energy(state, dofs, model_, out, threads_, &bond_groups_);
  ev.energy.load = add_load_energy(state, dofs, model_, pressure_, out);
  ev.gradient = std::move(out.gradient);
  if (need == Need::hessian) expected_triplets_ = out.triplets.size();
  ev.triplets = std::move(out.triplets);
  return ev;
}

}  // namespace oedo
