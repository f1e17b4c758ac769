#include "summary_text.hpp"

#include <fmt/format.h>

#include <set>

namespace oedo::cli {

std::string summary_text(const State& state, const Model& model, double pressure) {
  const Observables o = observe(state, model, pressure);
  std::set<int> aggregates(state.aggregate.begin(), state.aggregate.end());
  std::string s;
  s += fmt::format("N               {}  ({} aggregates, n_t = {} pins per sphere)\n", o.N, aggregates.size(),
                   state.pins_per_sphere);
  s += fmt::format("box             {:.6g} x {:.6g}{}\n", state.box.length.x(), state.box.length.y(),
                   state.box.periodic_z ? fmt::format(" x {:.6g} (periodic)", state.box.length.z()) : "");
  s += fmt::format("height H        {:.6g} [2a]{}\n", o.height,
                   state.has_walls ? fmt::format("  (walls at {:.6g} and {:.6g})", state.walls.bottom, state.walls.top)
                                   : "");
  s += fmt::format("phi             {:.6g}\n", o.phi);
  s += fmt::format("pressure        {:.6g} [P_o]\n", pressure);
  s += fmt::format("bonds           {}  ({:.3f} bonded neighbours per particle)\n", o.bonds,
                   o.bonded_neighbours_per_particle());
  s += fmt::format("contacts        {}  ({:.3f} per particle, {} wall contacts, {} rattlers)\n", o.contacts,
                   o.contacts_per_particle(), o.wall_contacts, o.rattlers);
  s += fmt::format("largest overlap {:.6g} [2a]  (hard limit {:.6g})\n", o.max_overlap, model.delta_max);
  s += fmt::format("energy [E_o]    bonds {:.6g}  core {:.6g}  walls {:.6g}  load {:.6g}  total H {:.6g}\n",
                   o.energy.bonds, o.energy.core, o.energy.walls, o.energy.load, o.energy.total());
  return s;
}

}  // namespace oedo::cli
