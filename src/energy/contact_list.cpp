#include "oedo/energy/contact_list.hpp"

#include <algorithm>
#include <cmath>

#include "oedo/model/cell_list.hpp"

namespace oedo {

const std::vector<CandidatePair>& ContactList::candidates(const State& state) {
  if (!covers(state)) rebuild(state);
  return pairs_;
}

bool ContactList::covers(const State& state) const {
  if (reference_.size() != state.position.size() || state.box.periodic_z != reference_box_.periodic_z)
    return false;
  Eigen::Vector3d stretch = Eigen::Vector3d::Ones();
  for (int c = 0; c < 3; ++c)
    if (state.box.periodic(c)) stretch[c] = state.box.length[c] / reference_box_.length[c];
  // The displacements as they are, with no periodic image: the pairs' images were fixed at the
  // search, so a sphere moved by a period (positions are never wrapped, but a state could come
  // wrapped) must force a new one. A pair's separation changed by at most |u_i| + |u_j| beyond the
  // affine stretch, so the two largest displacements bound it (twice the largest would refuse the
  // list whenever one sphere, a rattler say, moves alone). Roots at the end: sqrt is monotonic.
  double first = 0.0, second = 0.0;  // the two largest |u|^2, of different spheres
  for (std::size_t i = 0; i < reference_.size(); ++i) {
    const double u2 = (state.position[i] - stretch.cwiseProduct(reference_[i])).squaredNorm();
    if (u2 > second) {
      second = std::min(u2, first);
      first = std::max(u2, first);
    }
  }
  return stretch.minCoeff() * (contact_ + built_skin_) - (std::sqrt(first) + std::sqrt(second)) >= contact_;
}

void ContactList::rebuild(const State& state) {
  // The list's minimum images must be unique: a box shorter than 2 (contact + skin) gets a thinner skin.
  double shortest = INFINITY;
  for (int c = 0; c < 3; ++c)
    if (state.box.periodic(c)) shortest = std::min(shortest, state.box.length[c]);
  built_skin_ = std::clamp(0.999 * shortest / 2.0 - contact_, 0.0, skin_);
  const CellList cells(state.box, state.position, contact_ + built_skin_);
  const MinimumImage image(state.box);
  pairs_.clear();
  for (const auto& [i, j] : cells.sorted_pairs()) {
    const Eigen::Vector3d n = image.image_of(state.position[j] - state.position[i]);
    pairs_.push_back({i, j, {n.x(), n.y(), n.z()}});
  }
  reference_ = state.position;
  reference_box_ = state.box;
  ++rebuilds_;
}

}  // namespace oedo
