#pragma once
// The total enthalpy H = E_bonds + E_core + E_walls + (P V | P A H | slab potential) of one
// configuration at fixed bond topology and slab membership, with its gradient and sparse Hessian
// over the dofs of a DofMap (derivatives at zero perturbation: see apply_step).
#include <Eigen/SparseCore>
#include <array>
#include <vector>

#include "oedo/energy/assembly.hpp"
#include "oedo/energy/bond_groups.hpp"
#include "oedo/energy/contact_list.hpp"
#include "oedo/energy/dof_map.hpp"
#include "oedo/model/model.hpp"
#include "oedo/model/state.hpp"

namespace oedo {

struct EnergyParts {
  double bonds = 0.0;
  double core = 0.0;
  double walls = 0.0;
  double load = 0.0;  ///< P V, P A H, or the slab potential
  double total() const { return bonds + core + walls + load; }
};

struct Evaluation {
  EnergyParts energy;
  Eigen::VectorXd gradient;                      ///< empty for Need::value
  std::vector<Eigen::Triplet<double>> triplets;  ///< Hessian, upper triangle (row <= col), for Need::hessian
  /// false past the core's hard limit or with a box outside Model::box_in_domain. A Need::value
  /// evaluation past the limit stops after the core and wall terms: its bond and load parts stay 0.
  bool feasible = true;
  double max_overlap = 0.0;                      ///< largest pair or wall overlap
  int contacts = 0;                              ///< overlapping pairs
  int wall_contacts = 0;

  Eigen::SparseMatrix<double> hessian(int n_dofs) const;
};

/// The contacts a minimization may close: pairs (i < j) whose centres lie within 2a + margin, and
/// spheres within a + margin of the bottom or the top wall.
struct NearContacts {
  std::vector<std::pair<int, int>> pairs;
  std::vector<int> bottom, top;
};

/// A pair or wall contact inside the hard-limit barrier (overlap past Model::barrier_onset): its
/// barrier force and curvature (barrier_law: derivatives by the overlap) and the overlap's gradient
/// over the dofs, for solvers that treat the barrier's curvature apart (newton.hpp).
struct BarrierContact {
  /// i * (N + 2) + j for a pair i < j; j = N for the bottom wall, N + 1 for the top one.
  long long key = 0;
  double overlap = 0.0, gap = 0.0;  ///< gap = delta_max - overlap > 0
  double force = 0.0, curvature = 0.0;
  int terms = 0;                ///< used entries of dof / weight
  std::array<int, 7> dof{};     ///< d overlap / d x[dof[k]] = weight[k]
  std::array<double, 7> weight{};
};

class Enthalpy {
 public:
  /// pressure in simulation units (P/P_o times model.P_o).
  /// threads: for the bond and core terms (results are bit-identical for a given count).
  Enthalpy(const Model& model, double pressure, int threads = 1)
      : model_(model), pressure_(pressure), threads_(threads),
        contacts_(2.0 * model.a, kContactSkin * 2.0 * model.a) {}

  Evaluation evaluate(const State& state, const DofMap& dofs, Need need) const;
  /// Hands back an evaluation the caller is done with: the next Hessian evaluation writes its
  /// triplets into that storage, already mapped, instead of fresh pages (at N = 8000 a Hessian's
  /// triplets take tens of megabytes, above the size glibc serves from its heap).
  void recycle(Evaluation&& done) const;
  /// NearContacts at `state`, from a cell list: a function of the state alone. Empty pairs when a
  /// periodic length is not above 2 (2a + margin).
  NearContacts near_contacts(const State& state, double margin) const;
  /// Every contact of `state` inside the hard-limit barrier (none without the limit), pairs in the
  /// order of the candidate list, then the walls by sphere: a function of the state alone.
  std::vector<BarrierContact> barrier_contacts(const State& state, const DofMap& dofs) const;
  double pressure() const { return pressure_; }
  /// The thread count of the bond and core terms, which the solvers' assembly of the Hessian
  /// from its triplets shares.
  int threads() const { return threads_; }
  const Model& model() const { return model_; }
  /// How often the core's candidate contacts were searched anew (a diagnostic).
  int contact_searches() const { return contacts_.rebuilds(); }

  /// The Verlet skin in diameters: wide enough that a converging minimization searches rarely,
  /// narrow enough that the extra candidates cost little (0.4 diameter doubles them near jamming).
  static constexpr double kContactSkin = 0.2;

 private:
  Model model_;
  double pressure_;
  int threads_;
  mutable ContactList contacts_;  // caches: evaluate() stays a function of the state alone
  mutable int touching_ = -1;     ///< contacts at the last evaluation: which core loop is faster
  mutable BondGroups bond_groups_;
  /// Triplets of the last Hessian evaluation: the next one reserves that many (and an eighth more)
  /// instead of growing its vector by doubling. At N = 8000 the growth (copies of a vector of tens
  /// of megabytes, fresh pages each time) was a fifth of a Newton pass (bench/README.md).
  mutable std::size_t expected_triplets_ = 0;
  mutable std::vector<Eigen::Triplet<double>> spare_triplets_;
};

}  // namespace oedo
