#pragma once
// The total enthalpy H = E_bonds + E_core + E_walls + (P V | P A H | slab potential) of one
// configuration at fixed bond topology and slab membership, with its gradient and sparse Hessian
// over the dofs of a DofMap (derivatives at zero perturbation: see apply_step).
#include <Eigen/SparseCore>

#include "oedo/energy/assembly.hpp"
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
  std::vector<Eigen::Triplet<double>> triplets;  ///< Hessian, both triangles, for Need::hessian
  bool feasible = true;  ///< false past the core's hard limit or with a box outside Model::box_in_domain
  double max_overlap = 0.0;                      ///< largest pair or wall overlap
  int contacts = 0;                              ///< overlapping pairs
  int wall_contacts = 0;

  Eigen::SparseMatrix<double> hessian(int n_dofs) const;
};

class Enthalpy {
 public:
  /// pressure in simulation units (P/P_o times model.P_o).
  Enthalpy(const Model& model, double pressure) : model_(model), pressure_(pressure) {}

  Evaluation evaluate(const State& state, const DofMap& dofs, Need need) const;
  double pressure() const { return pressure_; }
  const Model& model() const { return model_; }

 private:
  Model model_;
  double pressure_;
};

}  // namespace oedo
