// Barrier duals (barrier_duals.hpp). The curvature K + (lambda - f)+ / gap is the pure log
// barrier's primal-dual curvature lambda / gap, floored at the barrier's own K and equal to it at
// lambda = f (so Newton's model is H's at convergence). lambda's update is the full primal-dual step:
// the barrier force linearized along the Newton step, f + sigma d_overlap with sigma the curvature
// the step was computed with. It takes the full step whatever fraction of the positions' step
// survives the halvings at the limit: that is what lets it learn the load ahead of the positions.
#include "barrier_duals.hpp"

#include <algorithm>

namespace oedo::detail {

void BarrierDuals::reset(const std::vector<BarrierContact>& contacts) {
  base_contacts_ = contacts;
  base_.clear();
  for (const BarrierContact& c : base_contacts_)
    if (c.force > 0.0 && c.curvature > 0.0) base_[c.key] = Dual{c.force, 0.0, &c};
}

double BarrierDuals::excess(const BarrierContact& c) const {
  const auto it = base_.find(c.key);
  if (it == base_.end() || !(c.gap > 0.0)) return 0.0;
  return std::max(it->second.lambda - c.force, 0.0) / c.gap;
}

void BarrierDuals::add_correction(const std::vector<BarrierContact>& contacts,
                                  std::vector<Eigen::Triplet<double>>& triplets) const {
  for (const BarrierContact& c : contacts) {
    const double extra = excess(c);
    if (extra == 0.0) continue;
    for (int a = 0; a < c.terms; ++a)
      for (int b = 0; b < c.terms; ++b)
        if (c.dof[a] <= c.dof[b]) triplets.emplace_back(c.dof[a], c.dof[b], extra * c.weight[a] * c.weight[b]);
  }
}

void BarrierDuals::advance(const Eigen::VectorXd& full, const std::vector<BarrierContact>& now) {
  std::unordered_map<long long, double> next;
  for (const auto& [key, d] : base_) {
    double change = 0.0;
    for (int a = 0; a < d.contact->terms; ++a) change += d.contact->weight[a] * full[d.contact->dof[a]];
    const double sigma = d.contact->curvature + d.excess;
    // Fraction to the boundary on lambda alone: it keeps at least 1 % of its value.
    next[key] = std::max(d.contact->force + sigma * change, 0.01 * d.lambda);
  }
  base_contacts_ = now;
  base_.clear();
  for (const BarrierContact& c : base_contacts_) {
    if (!(c.force > 0.0) || !(c.curvature > 0.0)) continue;
    const auto it = next.find(c.key);
    const double lambda = it == next.end() ? c.force : std::clamp(it->second, c.force, c.force * spread_);
    base_[c.key] = Dual{lambda, std::max(lambda - c.force, 0.0) / c.gap, &c};
  }
}

}  // namespace oedo::detail
