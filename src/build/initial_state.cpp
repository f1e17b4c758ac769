// Assembles the initial state from the builders. The only choices made here are the box height
// (see bulk_height) and the aggregate ids of bodies that are not aggregates.
#include "oedo/build/initial_state.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "oedo/build/common.hpp"
#include "oedo/build/import.hpp"
#include "oedo/build/lattices.hpp"
#include "oedo/build/pins.hpp"
#include "oedo/build/random_packing.hpp"
#include "oedo/build/rng.hpp"
#include "oedo/build/sediment.hpp"
#include "oedo/model/bond_pass.hpp"
#include "oedo/scene/errors.hpp"

namespace oedo {

namespace {

std::pair<double, double> z_range(const std::vector<Eigen::Vector3d>& x) {
  double lo = x.front().z(), hi = lo;
  for (const auto& p : x) {
    lo = std::min(lo, p.z());
    hi = std::max(hi, p.z());
  }
  return {lo, hi};
}

/// The column height H = max z - min z + 2a.
double column_height(const std::vector<Eigen::Vector3d>& x, double a) {
  const auto [lo, hi] = z_range(x);
  return hi - lo + 2.0 * a;
}

/// The bulk period for spheres that were not placed in a periodic box: box.Lz if given, else
/// their height H, so that the top layer at most touches the periodic image of the bottom one.
double bulk_height(const Scene& scene, const std::vector<Eigen::Vector3d>& x, double a) {
  return scene.box.Lz > 0.0 ? scene.box.Lz : column_height(x, a);
}

}  // namespace

State build_initial_state(const Scene& scene, const Model& model) {
  const double a = model.a;
  const double Lx = scene.box.Lx, Ly = scene.box.Ly;
  const bool bulk = scene.loading.model == LoadingModel::bulk;
  for (const auto& [name, L] : {std::pair{"box.Lx", Lx}, std::pair{"box.Ly", Ly}})
    if (!(L > 2.0 * model.bond_reach()))
      throw InputError(fmt::format("{} = {}: must exceed 2 (2a + bonds.l_a) = {} so that the minimum image is unique",
                                   name, L, 2.0 * model.bond_reach()));

  State state;
  state.box.periodic_z = bulk;
  std::vector<Eigen::Quaterniond> orientation;
  switch (scene.initial.kind) {
    case InitialKind::sediment: {
      Rng shapes = make_stream(scene.seed, RngStream::aggregates);
      Rng deposition = make_stream(scene.seed, RngStream::deposition);
      Sediment sed =
          deposit_sediment({scene.system.N, scene.initial.aggregate_size, 2.0 * a + scene.initial.contact_gap, Lx, Ly},
                           shapes, deposition);
      state.position = std::move(sed.position);
      state.aggregate = std::move(sed.aggregate);
      break;
    }
    case InitialKind::random: {
      const double Lz = (bulk && scene.box.Lz > 0.0)
                            ? scene.box.Lz
                            : height_for_volume_fraction(scene.system.N, Lx, Ly, scene.initial.phi);
      state.box.length = {Lx, Ly, Lz};
      Rng rng = make_stream(scene.seed, RngStream::packing);
      state.position = random_packing(scene.system.N, state.box, rng);
      state.aggregate.resize(state.position.size());
      std::iota(state.aggregate.begin(), state.aggregate.end(), 0);  // every sphere on its own
      break;
    }
    case InitialKind::two_spheres:
      state.position = two_spheres(Lx, Ly);
      break;
    case InitialKind::tetrahedron:
      state.position = tetrahedron(Lx, Ly);
      break;
    case InitialKind::column:
      state.position = triangular_column(scene.initial.column_layers, scene.initial.column_missing, Lx, Ly);
      break;
    case InitialKind::file: {
      ImportedSpheres in = read_sphere_file(scene.initial.file);
      state.box.length = {Lx, Ly, bulk ? bulk_height(scene, in.position, a) : column_height(in.position, a)};
      check_overlaps(in, state.box, a, model.hard_limit ? model.delta_max : 2.0 * a, scene.initial.file);
      state.position = std::move(in.position);
      orientation = std::move(in.orientation);
      state.aggregate = std::move(in.aggregate);
      break;
    }
  }
  const int N = state.size();
  if (N == 0) throw InputError(fmt::format("system.N = {}: the initial state needs at least one sphere", N));
  if (state.aggregate.empty()) state.aggregate.assign(N, 0);  // a lattice is one body
  if (orientation.empty()) orientation.assign(N, Eigen::Quaterniond::Identity());
  state.orientation = std::move(orientation);
  if (scene.initial.kind != InitialKind::random && scene.initial.kind != InitialKind::file)
    state.box.length = {Lx, Ly, bulk ? bulk_height(scene, state.position, a) : column_height(state.position, a)};
  if (bulk && state.box.length.z() <= 2.0 * model.bond_reach())
    throw InputError(fmt::format("box.Lz = {}: the bulk period must exceed 2 (2a + bonds.l_a) = {}",
                                 state.box.length.z(), 2.0 * model.bond_reach()));

  // Frictionless spheres carry no pins: nothing would ever read them (and sampling 200 per sphere
  // by random sequential addition costs more than a soft-sphere minimization).
  const int n_t = model.bond_mode == BondMode::none ? 0 : scene.system.pins_per_sphere;
  state.pins_per_sphere = n_t;
  std::vector<Eigen::Vector3d> all_pins;
  all_pins.reserve(static_cast<std::size_t>(N) * n_t);
  PinSampler sampler(n_t, scene.system.theta_min);
  Rng pin_rng = make_stream(scene.seed, RngStream::pins);
  for (int i = 0; i < N; ++i) {
    const auto pins = sampler.sample(pin_rng);
    all_pins.insert(all_pins.end(), pins.begin(), pins.end());
  }
  state.set_pins(std::move(all_pins));
  state.bonds = BondList(N, n_t);

  if (scene.loading.model == LoadingModel::piston) {
    const auto [lo, hi] = z_range(state.position);
    state.has_walls = true;
    state.walls = {lo - a, hi + a};
  }
  if (model.bond_mode != BondMode::none) create_bonds(state, model);
  return state;
}

}  // namespace oedo
