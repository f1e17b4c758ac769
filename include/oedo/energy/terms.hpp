#pragma once
// The energy terms of the enthalpy, one file each under src/energy/. Each adds its value to the
// returned total and its gradient / Hessian to the assembly, over the dofs of the map.
#include <cstddef>
#include <utility>
#include <vector>

#include "oedo/energy/assembly.hpp"
#include "oedo/energy/bond_groups.hpp"
#include "oedo/energy/contact_list.hpp"
#include "oedo/energy/dof_map.hpp"
#include "oedo/model/model.hpp"
#include "oedo/model/state.hpp"

namespace oedo {

/// Harmonic springs between bonded pins: sum k (l - l_o)^2 / 2. `threads` > 1 splits the bond
/// pairs (chunks.hpp: deterministic for a given count). `groups`: a cache of the bonds grouped by
/// pair, updated here (results do not depend on it); without, the grouping is done for this call.
double add_bond_energy(const State& state, const DofMap& dofs, const Model& model, Assembly& out, int threads = 1,
                       BondGroups* groups = nullptr);

struct CoreResult {
  double energy = 0.0;
  double max_overlap = 0.0;  ///< largest pair overlap delta = 2a - r
  int contacts = 0;          ///< pairs with delta > 0
};
/// How add_core_energy walks a candidate list for a value or a gradient without box strain: with
/// a branch per candidate on whether it touches, or without (the law at zero overlap for those
/// apart). Both give the same results bit for bit (up to the sign of a zero); which is faster
/// depends on whether the branch predictor can foresee the branch (core_loop_for).
enum class CoreLoop { branching, branchless };

/// The faster loop for a list of `candidates` of which `touching` touched at the last evaluation
/// (-1: not known). The branch is foreseeable when nearly all or nearly none of the candidates
/// touch, or when the list is short enough for the predictor to learn its pattern between
/// evaluations. Measured on this project's machine (AMD Zen 5; bench/README.md, session 25): near
/// jamming (62 % touching) the branching loop is 1.14x faster over whole solves at 21000
/// candidates (N = 4000), even at N = 8000 (about 42000) and 1.33x slower at 84000 (N = 16000); over one 84000-candidate list, per
/// candidate, the branchless loop is faster from 23 % to 83 % touching and slower at 12 % and 93 %.
inline constexpr std::size_t kBranchlessCandidates = 40000;
inline CoreLoop core_loop_for(std::size_t candidates, int touching) {
  if (candidates < kBranchlessCandidates || touching < 0) return CoreLoop::branching;
  const double share = static_cast<double>(touching) / static_cast<double>(candidates);
  return share >= 0.2 && share <= 0.85 ? CoreLoop::branchless : CoreLoop::branching;
}

/// Soft core of overlapping pairs (and its hard-limit barrier). Pairs from `candidates` (a
/// ContactList's, covering the state; split over `threads`) or, without, from a cell list.
CoreResult add_core_energy(const State& state, const DofMap& dofs, const Model& model, Assembly& out,
                           const std::vector<CandidatePair>* candidates = nullptr, int threads = 1,
                           CoreLoop loop = CoreLoop::branching);

/// Piston walls: the core law of overlap a - (distance to the wall). Zero without walls.
CoreResult add_wall_energy(const State& state, const DofMap& dofs, const Model& model, Assembly& out);

/// The work of the load at pressure P (simulation units): P A H (piston), P V (bulk), or the slab
/// potential with the centre-of-mass constraint folded in (the imbalance spread over all spheres).
double add_load_energy(const State& state, const DofMap& dofs, const Model& model, double pressure,
                       Assembly& out);

/// Recomputes which spheres intersect the bottom and top slabs of thickness a.
SlabMembership slab_membership(const State& state, double a);

}  // namespace oedo
