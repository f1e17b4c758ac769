#include "oedo/energy/bond_groups.hpp"

#include <algorithm>

namespace oedo {

namespace {

/// Bond indices grouped by (i, j), the list order kept within a pair (two stable counting sorts,
/// O(bonds)), so that sums, and hence results, do not depend on how the list was built up.
std::vector<int> grouped_by_pair(const std::vector<Bond>& bonds, int n_spheres) {
  std::vector<int> by_j(bonds.size()), out(bonds.size()), count(n_spheres + 1);
  auto counting_pass = [&](const std::vector<int>* in, std::vector<int>& result, auto key) {
    std::fill(count.begin(), count.end(), 0);
    for (const Bond& b : bonds) ++count[key(b) + 1];
    for (int s = 0; s < n_spheres; ++s) count[s + 1] += count[s];
    for (std::size_t n = 0; n < bonds.size(); ++n) {
      const int u = in ? (*in)[n] : static_cast<int>(n);
      result[count[key(bonds[u])]++] = u;
    }
  };
  counting_pass(nullptr, by_j, [](const Bond& b) { return b.j; });
  counting_pass(&by_j, out, [](const Bond& b) { return b.i; });
  return out;
}

}  // namespace

void BondGroups::update(const State& state) {
  const std::vector<Bond>& bonds = state.bonds.bonds();
  if (state.size() == n_spheres_ && state.bonds.version() == version_ &&
      state.shared_pins() == source_pins_)
    return;
  ++rebuilds_;
  version_ = state.bonds.version();
  source_pins_ = state.shared_pins();
  n_spheres_ = state.size();
  pairs_.clear();
  pins_.clear();
  pins_.reserve(bonds.size());
  for (int u : grouped_by_pair(bonds, n_spheres_)) {
    const Bond& b = bonds[u];
    // Bonds of one (i, j) are adjacent; two images of one j (a box under 2 diameters) are not
    // grouped together, only split where they alternate.
    if (pairs_.empty() || pairs_.back().i != b.i || pairs_.back().j != b.j || pairs_.back().image != b.image) {
      const int at = static_cast<int>(pins_.size());
      pairs_.push_back(Pair{b.i, b.j, b.image, at, at});
    }
    pins_.push_back(Pins{state.pin(b.i, b.p), state.pin(b.j, b.q), b.p, b.q});
    pairs_.back().end = static_cast<int>(pins_.size());
  }
}

}  // namespace oedo
