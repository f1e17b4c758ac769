// The pairs and wall contacts within a margin of touching (enthalpy.hpp): what Newton reserves
// room for in the Hessian's pattern, so that a contact closing within the minimization does not
// change the pattern and cost a new symbolic analysis.
#include "oedo/energy/enthalpy.hpp"
#include "oedo/model/cell_list.hpp"

namespace oedo {

NearContacts Enthalpy::near_contacts(const State& state, double margin) const {
  NearContacts near;
  const double reach = 2.0 * model_.a + margin;
  bool fits = true;
  for (int c = 0; c < 3; ++c)
    if (state.box.periodic(c) && !(state.box.length[c] > 2.0 * reach)) fits = false;
  if (fits && state.size() > 1)
    CellList(state.box, state.position, reach).for_each_pair([&](int i, int j, const Eigen::Vector3d&) {
      near.pairs.emplace_back(i, j);
    });
  if (state.has_walls)
    for (int i = 0; i < state.size(); ++i) {
      const double z = state.position[i].z();
      if (z - state.walls.bottom < model_.a + margin) near.bottom.push_back(i);
      if (state.walls.top - z < model_.a + margin) near.top.push_back(i);
    }
  return near;
}

}  // namespace oedo
