#pragma once
// The physical constants of one scene in simulation units (a = 1/2, k = 1, m = 1), derived once
// from the scene. Every energy term and builder reads these, never the raw scene numbers.
#include <algorithm>

#include "oedo/model/box.hpp"
#include "oedo/scene/scene.hpp"

namespace oedo {

struct Model {
  double a = 0.5;          ///< sphere radius
  double k = 1.0;          ///< stiffness of one spring
  double l_o = 0.5;        ///< spring rest length
  double l_a = 0.5;        ///< creation distance between two free pins
  double l_max = 2.0;      ///< break length, l_o (1 + sqrt(E_d/E_o))
  double E_o = 0.125;      ///< energy unit k l_o^2 / 2
  double E_d = 1.125;      ///< energy released by one break, k (l_max - l_o)^2 / 2
  double P_o = 0.0;        ///< pressure unit k l_o / (pi a^2)
  double k_c = 45.0;       ///< core stiffness
  bool hard_limit = true;  ///< overlap bounded by delta_max
  double delta_max = 0.05; ///< a / 10
  double barrier_onset = 0.025;  ///< overlap at which the hard-limit barrier starts
  BondMode bond_mode = BondMode::breakable;
  BreakRule break_rule = BreakRule::all_over_limit;
  LoadingModel loading = LoadingModel::piston;
  BoxMode box_mode = BoxMode::z;

  static Model from_scene(const Scene& scene);

  /// Centre distance below which two spheres may share a bond: pins within l_a.
  double bond_reach() const { return 2.0 * a + l_a; }
  /// The shortest periodic box length the model is defined for: every neighbour search (contacts,
  /// counted at 2a (1 + 1e-9); new bonds, at bond_reach() when bonds can be created) needs a unique
  /// minimum image, so twice its reach. Solvers treat shorter boxes as outside the domain.
  double min_periodic_length() const {
    const double contact = 2.0 * a * (1.0 + 1e-9);
    return 2.0 * (bond_mode == BondMode::breakable ? std::max(contact, bond_reach()) : contact);
  }
  /// Whether every periodic length of a box exceeds min_periodic_length().
  bool box_in_domain(const PeriodicBox& box) const {
    for (int c = 0; c < 3; ++c)
      if (box.periodic(c) && !(box.length[c] > min_periodic_length())) return false;
    return true;
  }
};

}  // namespace oedo
