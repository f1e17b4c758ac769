#include "oedo/analysis/observables.hpp"

#include <algorithm>
#include <numbers>
#include <set>

#include "oedo/model/cell_list.hpp"

namespace oedo {

double column_height(const State& state, const Model& model) {
  switch (model.loading) {
    case LoadingModel::piston: return state.walls.height();
    case LoadingModel::bulk: return state.box.length.z();
    case LoadingModel::slab: break;
  }
  if (state.size() == 0) return 0.0;
  auto [lo, hi] = std::minmax_element(state.position.begin(), state.position.end(),
                                      [](const auto& u, const auto& v) { return u.z() < v.z(); });
  return hi->z() - lo->z() + 2.0 * model.a;
}

Observables observe(const State& state, const Model& model, double pressure) {
  Observables o;
  o.N = state.size();
  o.height = column_height(state, model);
  const double volume = state.box.area() * o.height;
  o.phi = volume > 0 ? o.N * 4.0 / 3.0 * std::numbers::pi * model.a * model.a * model.a / volume : 0.0;

  const DofMap dofs = DofMap::build(state, model);
  const Evaluation ev = Enthalpy(model, pressure * model.P_o).evaluate(state, dofs, Need::value);
  o.energy = {ev.energy.bonds / model.E_o, ev.energy.core / model.E_o, ev.energy.walls / model.E_o,
              ev.energy.load / model.E_o};
  o.max_overlap = ev.max_overlap;
  o.wall_contacts = ev.wall_contacts;

  o.bonds = state.bonds.size();
  std::set<std::pair<int, int>> bonded;
  for (const Bond& b : state.bonds.bonds()) bonded.insert({std::min(b.i, b.j), std::max(b.i, b.j)});
  o.bonded_pairs = static_cast<int>(bonded.size());

  // Contacts per sphere, walls included; rattlers are peeled off until every remaining unbonded
  // sphere has at least d + 1 = 4 contacts with non-rattlers (the usual jamming convention).
  std::vector<std::vector<int>> touching(o.N);
  std::vector<int> wall_touch(o.N, 0);
  // Spheres of an aggregate touch at 2a to round-off: count them as contacts.
  CellList cells(state.box, state.position, 2.0 * model.a * (1.0 + 1e-9));
  cells.for_each_pair([&](int i, int j, const Eigen::Vector3d&) {
    touching[i].push_back(j);
    touching[j].push_back(i);
    ++o.contacts;
  });
  if (state.has_walls)
    for (int i = 0; i < o.N; ++i) {
      const double z = state.position[i].z();
      wall_touch[i] = (z - state.walls.bottom < model.a * (1.0 + 1e-9)) + (state.walls.top - z < model.a * (1.0 + 1e-9));
    }
  const std::vector<int> bonds_of = state.bonds.count_per_sphere(o.N);
  std::vector<char> rattler(o.N, 0);
  for (bool changed = true; changed;) {
    changed = false;
    for (int i = 0; i < o.N; ++i) {
      if (rattler[i] || bonds_of[i] > 0) continue;
      int n = wall_touch[i];
      for (int j : touching[i]) n += !rattler[j];
      if (n < 4) rattler[i] = changed = true;
    }
  }
  o.rattlers = static_cast<int>(std::count(rattler.begin(), rattler.end(), 1));
  return o;
}

}  // namespace oedo
