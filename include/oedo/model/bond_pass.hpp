#pragma once
// The bond create/break pass of the paper's Sec. II C, between minimizations.
#include "oedo/model/model.hpp"
#include "oedo/model/state.hpp"

namespace oedo {

struct BondPassReport {
  int broken = 0;
  int created = 0;
  double dissipated = 0.0;  ///< stored energy of the broken bonds [simulation units]
  bool changed() const { return broken > 0 || created > 0; }
};

/// Breaks bonds longer than l_max: every one (BreakRule::all_over_limit) or only the most
/// stretched (BreakRule::most_stretched). Never called in permanent or none mode.
BondPassReport break_bonds(State& state, const Model& model);

/// Creates bonds between free pins of different spheres closer than l_a, shortest first, ties
/// broken by (i, p, j, q). Candidates come from a cell list over sphere centres.
BondPassReport create_bonds(State& state, const Model& model);

/// The full pass: break, then create. A no-op in none and permanent modes.
BondPassReport bond_pass(State& state, const Model& model);

/// Length of one bond, with the minimum image.
double bond_length(const State& state, const Bond& b, double a);

}  // namespace oedo
