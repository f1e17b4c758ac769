#pragma once
// Which degrees of freedom a configuration has, and where each sits in the solver's vector.
// Only what the scene needs: translations always; a rotation only for a sphere that carries a
// bond (nothing else exerts a torque); two wall heights for the piston; one box strain in bulk.
#include <Eigen/Core>
#include <vector>

#include "oedo/model/model.hpp"
#include "oedo/model/state.hpp"

namespace oedo {

struct DofMap {
  std::vector<int> translation;  ///< first of three dofs of each sphere's centre
  std::vector<int> rotation;     ///< first of three rotation-vector dofs, or -1
  int wall_bottom = -1;          ///< piston walls, or -1
  int wall_top = -1;
  int box_strain = -1;           ///< bulk log-strain of the box (iso or z), or -1
  BoxMode box_mode = BoxMode::fixed;
  int size = 0;

  static DofMap build(const State& state, const Model& model);
  int rotating_spheres() const;
  /// The block of each dof, nondecreasing: a sphere's translation, its rotation, each wall, the box
  /// strain. Hessian entries come in full blocks, the unit a sparsity pattern is kept in.
  std::vector<int> groups() const;
};

/// Moves the state along a tangent vector: x += dx, q = exp(dtheta) q, walls += dh; a box strain
/// de maps x -> D(de) x and L -> D(de) L with D = e^de (iso) or diag(1, 1, e^de) (z).
void apply_step(State& state, const DofMap& dofs, const Eigen::VectorXd& step);

}  // namespace oedo
