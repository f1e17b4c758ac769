#pragma once
// A small fresh aggregate sediment (64 spheres, box 5.5 x 5.5, pistons, the default bonds): bonds
// by the thousand, rotations and a few contacts, built in a few milliseconds. For the energy tests
// that need real bond topology rather than a random cluster.
#include "oedo/build/initial_state.hpp"
#include "oedo/model/model.hpp"
#include "oedo/model/state.hpp"

namespace oedo::testing {

struct SmallSediment {
  Model model;
  State state;
};

inline SmallSediment small_sediment() {
  Scene scene;
  scene.system.N = 64;
  scene.box.Lx = scene.box.Ly = 5.5;
  SmallSediment s{Model::from_scene(scene), {}};
  s.state = build_initial_state(scene, s.model);
  return s;
}

}  // namespace oedo::testing
