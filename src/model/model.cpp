#include "oedo/model/model.hpp"

#include <cmath>
#include <numbers>

namespace oedo {

Model Model::from_scene(const Scene& scene) {
  Model m;
  m.l_o = scene.bonds.rest_length;
  m.l_a = scene.bonds.creation_length;
  m.E_o = m.k * m.l_o * m.l_o / 2.0;
  m.E_d = scene.bonds.fragility * m.E_o;
  m.l_max = m.l_o * (1.0 + std::sqrt(scene.bonds.fragility));
  m.P_o = m.k * m.l_o / (std::numbers::pi * m.a * m.a);
  m.k_c = scene.core.stiffness > 0.0 ? scene.core.stiffness : scene.core.c_core * m.E_d / (m.a * m.a);
  m.hard_limit = scene.core.hard_limit;
  m.delta_max = m.a / 10.0;
  m.barrier_onset = scene.core.barrier_onset * m.delta_max;
  m.bond_mode = scene.bonds.mode;
  m.break_rule = scene.bonds.breaking;
  m.loading = scene.loading.model;
  m.box_mode = scene.loading.box;
  return m;
}

}  // namespace oedo
