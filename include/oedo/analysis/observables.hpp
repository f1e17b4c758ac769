#pragma once
// What one looks at in a configuration: volume fraction, height, energies, bonds, contacts,
// rattlers, the largest overlap. Everything in the user's reduced units (2a, E_o, P/P_o).
#include "oedo/energy/enthalpy.hpp"
#include "oedo/model/model.hpp"
#include "oedo/model/state.hpp"

namespace oedo {

struct Observables {
  int N = 0;
  double height = 0.0;        ///< H [2a]: wall gap (piston), column extent (slab), L_z (bulk)
  double phi = 0.0;           ///< N (4/3) pi a^3 / (A H)
  EnergyParts energy;         ///< [E_o]
  int bonds = 0;
  int bonded_pairs = 0;       ///< distinct sphere pairs sharing at least one bond
  int contacts = 0;           ///< sphere pairs at r <= 2a (to a relative 1e-9: aggregates touch exactly)
  int wall_contacts = 0;
  int rattlers = 0;           ///< no bond and, after removing rattlers iteratively, < 4 contacts
  double max_overlap = 0.0;   ///< [2a], pairs and walls
  double contacts_per_particle() const { return N > 0 ? 2.0 * contacts / N : 0.0; }
  double bonded_neighbours_per_particle() const { return N > 0 ? 2.0 * bonded_pairs / N : 0.0; }
};

/// Column height H by the loading model's definition.
double column_height(const State& state, const Model& model);

/// pressure in P/P_o.
Observables observe(const State& state, const Model& model, double pressure);

}  // namespace oedo
