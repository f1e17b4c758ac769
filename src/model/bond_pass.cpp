// Bond creation and breaking between minimizations (paper Sec. II C). Deterministic: candidates
// are ordered by length, then by (i, p, j, q), so a pass depends only on the configuration.
#include "oedo/model/bond_pass.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <tuple>

#include "oedo/model/cell_list.hpp"

namespace oedo {

double bond_length(const State& state, const Bond& b, double a) {
  const Eigen::Vector3d d = state.separation(b) + state.pin_offset(b.j, b.q, a) - state.pin_offset(b.i, b.p, a);
  return d.norm();
}

BondPassReport break_bonds(State& state, const Model& model) {
  BondPassReport report;
  const auto& bonds = state.bonds.bonds();
  std::vector<char> flagged(bonds.size(), 0);
  int most = -1;
  double longest = model.l_max;
  for (std::size_t n = 0; n < bonds.size(); ++n) {
    const double l = bond_length(state, bonds[n], model.a);
    if (l <= model.l_max) continue;
    if (model.break_rule == BreakRule::all_over_limit) {
      flagged[n] = 1;
      report.dissipated += 0.5 * model.k * (l - model.l_o) * (l - model.l_o);
    } else if (l > longest) {
      longest = l;
      most = static_cast<int>(n);
    }
  }
  if (most >= 0) {
    flagged[most] = 1;
    report.dissipated = 0.5 * model.k * (longest - model.l_o) * (longest - model.l_o);
  }
  report.broken = static_cast<int>(std::count(flagged.begin(), flagged.end(), 1));
  if (report.broken > 0) state.bonds.remove_if_flagged(flagged);
  return report;
}

namespace {

struct Candidate {
  double length;
  Bond bond;
  bool operator<(const Candidate& o) const {
    return std::tie(length, bond.i, bond.p, bond.j, bond.q) <
           std::tie(o.length, o.bond.i, o.bond.p, o.bond.j, o.bond.q);
  }
};

}  // namespace

BondPassReport create_bonds(State& state, const Model& model) {
  BondPassReport report;
  const int n = state.size(), n_t = state.pins_per_sphere;
  if (n_t == 0 || n < 2) return report;

  std::vector<Eigen::Vector3d> offset(static_cast<std::size_t>(n) * n_t);
  for (int i = 0; i < n; ++i)
    for (int p = 0; p < n_t; ++p) offset[static_cast<std::size_t>(i) * n_t + p] = state.pin_offset(i, p, model.a);

  // A pin of sphere i can meet a pin of sphere j only if it lies within a + l_a of x_j:
  // filtering each side first turns n_t^2 tests per pair into a few hundred.
  const double reach2 = (model.a + model.l_a) * (model.a + model.l_a);
  const double l_a2 = model.l_a * model.l_a;
  std::vector<Candidate> candidates;
  std::vector<int> near_i, near_j;
  CellList cells(state.box, state.position, model.bond_reach());
  cells.for_each_pair([&](int i, int j, const Eigen::Vector3d& d) {
    near_i.clear();
    near_j.clear();
    // The cell list pairs minimum images: the bond keeps that image of j for life.
    const std::array<int, 3> image = state.box.image_of(state.position[j] - state.position[i]);
    for (int p = 0; p < n_t; ++p) {
      if (state.bonds.pin_free(i, p) && (offset[std::size_t(i) * n_t + p] - d).squaredNorm() < reach2)
        near_i.push_back(p);
      if (state.bonds.pin_free(j, p) && (offset[std::size_t(j) * n_t + p] + d).squaredNorm() < reach2)
        near_j.push_back(p);
    }
    for (int p : near_i)
      for (int q : near_j) {
        const double l2 = (d + offset[std::size_t(j) * n_t + q] - offset[std::size_t(i) * n_t + p]).squaredNorm();
        if (l2 < l_a2) candidates.push_back({std::sqrt(l2), Bond{i, p, j, q, image}});
      }
  });

  std::sort(candidates.begin(), candidates.end());
  for (const Candidate& c : candidates) {
    if (!state.bonds.pin_free(c.bond.i, c.bond.p) || !state.bonds.pin_free(c.bond.j, c.bond.q)) continue;
    state.bonds.add(c.bond);
    ++report.created;
  }
  return report;
}

BondPassReport bond_pass(State& state, const Model& model) {
  if (model.bond_mode != BondMode::breakable) return {};
  BondPassReport report = break_bonds(state, model);
  const BondPassReport made = create_bonds(state, model);
  report.created = made.created;
  return report;
}

}  // namespace oedo
