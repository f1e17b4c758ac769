#pragma once
// The state a run starts from: the box, the spheres of initial.kind (sediment, random packing,
// lattice or file) with identity orientations (file: as given), their pins, walls for the piston
// model, and the first bond pass unless bonds.mode = none. A pure function of the scene: pins,
// aggregate shapes, deposition and random packing each draw from their own stream of scene.seed.
#include "oedo/model/model.hpp"
#include "oedo/model/state.hpp"
#include "oedo/scene/scene.hpp"

namespace oedo {

/// The slab membership is left empty (the loading code fills it). Throws InputError for a scene
/// the builders cannot realise (pins that do not fit, a random packing too dense, a bad file).
State build_initial_state(const Scene& scene, const Model& model);

}  // namespace oedo
