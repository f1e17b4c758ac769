#pragma once
// Primal-dual curvature for the hard-limit barrier (interior-point practice, e.g. Wachter and
// Biegler, Math. Program. 106 (2006) 25). The enthalpy's Hessian gives a contact pressed into the
// barrier the curvature of the barrier at its present gap to the limit, far too soft when the load
// will press it much closer: the Newton step overshoots the limit and is halved, iteration after
// iteration, while the contact creeps in (the gap halving each time). Here each barrier contact
// carries an estimate lambda of the force it will bear, and its curvature K grows by
// (lambda - force)+ / gap. Once lambda knows the load F, one step of a lone contact lands at
// gap * force / F > 0, about where the barrier balances F, instead of past the limit. The gradient,
// hence the minimum, is the enthalpy's own; as the minimization converges lambda -> force and
// Newton's model turns back into H's.
#include <Eigen/SparseCore>
#include <unordered_map>
#include <vector>

#include "oedo/energy/enthalpy.hpp"

namespace oedo::detail {

class BarrierDuals {
 public:
  /// lambda stays within [force, force * spread] of the contact's present barrier force. Never
  /// below it: a curvature below the barrier's own (after a closing step the linearized lambda falls
  /// short of the steeper barrier's force) made three of the main job's steps (P/P_o = 126-316)
  /// dearer than without duals, 47, 142, 187 -> 56-69, 164-194, 371-526 iterations.
  explicit BarrierDuals(double spread) : spread_(spread) {}

  /// Starts over at `contacts` (the state a step starts from) with lambda = force.
  void reset(const std::vector<BarrierContact>& contacts);
  /// Adds to `triplets` (the upper triangle, as Assembly stores it) (lambda - force)+ / gap g g^T
  /// for every contact, g the gradient of its overlap; contacts without an estimate (new to the
  /// barrier) add nothing.
  void add_correction(const std::vector<BarrierContact>& contacts, std::vector<Eigen::Triplet<double>>& triplets) const;
  /// After a step from the contacts last passed to reset / advance, along the Newton step `full`
  /// (of which some fraction was taken), to the state whose contacts are `now`.
  void advance(const Eigen::VectorXd& full, const std::vector<BarrierContact>& now);

 private:
  struct Dual {
    double lambda = 0.0, excess = 0.0;
    const BarrierContact* contact = nullptr;  ///< in base_contacts_: its force and curvature
  };
  /// The curvature added to c's barrier curvature: (lambda - force)+ / gap.
  double excess(const BarrierContact& c) const;

  double spread_;
  std::vector<BarrierContact> base_contacts_;
  std::unordered_map<long long, Dual> base_;
};

}  // namespace oedo::detail
