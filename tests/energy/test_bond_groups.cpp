// The bond grouping cache (bond_groups.hpp): every bond in exactly one contiguous pair group, and
// an Enthalpy that keeps the cache across evaluations gives, after the bonds change, exactly what a
// fresh Enthalpy gives (a stale cache would keep summing the old bonds).
#include <gtest/gtest.h>

#include <array>
#include <set>
#include <tuple>

#include "oedo/energy/bond_groups.hpp"
#include "oedo/energy/enthalpy.hpp"
#include "support/small_sediment.hpp"

namespace oedo {
namespace {

using testing::small_sediment;
using Sediment = testing::SmallSediment;

TEST(BondGroups, EveryBondSitsInOneContiguousGroupOfItsPair) {
  const Sediment s = small_sediment();
  const auto& bonds = s.state.bonds.bonds();
  ASSERT_GT(bonds.size(), 1000u);
  BondGroups groups;
  groups.update(s.state);
  // The bonds as (i, j, image, p, q), against what the groups hold.
  std::multiset<std::tuple<int, int, std::array<int, 3>, int, int>> want, got;
  for (const Bond& b : bonds) want.insert({b.i, b.j, b.image, b.p, b.q});
  std::set<std::tuple<int, int, std::array<int, 3>>> seen;
  int next = 0;
  for (const auto& pair : groups.pairs()) {
    EXPECT_EQ(pair.begin, next) << "groups tile pins() in order";
    EXPECT_LT(pair.begin, pair.end);
    next = pair.end;
    EXPECT_TRUE(seen.insert({pair.i, pair.j, pair.image}).second) << "pair " << pair.i << "-" << pair.j << " split";
    for (int u = pair.begin; u < pair.end; ++u) {
      const BondGroups::Pins& pins = groups.pins()[u];
      got.insert({pair.i, pair.j, pair.image, pins.p, pins.q});
      EXPECT_TRUE(pins.u_i == s.state.pin(pair.i, pins.p) && pins.u_j == s.state.pin(pair.j, pins.q))
          << "the pin vectors of bond " << u;
    }
  }
  EXPECT_EQ(next, static_cast<int>(bonds.size()));
  EXPECT_TRUE(got == want);
}

TEST(BondGroups, AKeptCacheFollowsTheBondList) {
  Sediment s = small_sediment();
  const DofMap dofs = DofMap::build(s.state, s.model);
  const Enthalpy kept(s.model, 0.3 * s.model.P_o);
  const Evaluation before = kept.evaluate(s.state, dofs, Need::hessian);

  // Drop every tenth bond: fewer bonds, some pairs gone or thinner.
  std::vector<char> flagged(s.state.bonds.size(), 0);
  for (std::size_t k = 0; k < flagged.size(); k += 10) flagged[k] = 1;
  s.state.bonds.remove_if_flagged(flagged);

  const Evaluation after = kept.evaluate(s.state, dofs, Need::hessian);
  const Evaluation fresh = Enthalpy(s.model, 0.3 * s.model.P_o).evaluate(s.state, dofs, Need::hessian);
  EXPECT_NE(after.energy.bonds, before.energy.bonds);
  EXPECT_EQ(after.energy.bonds, fresh.energy.bonds);
  EXPECT_TRUE(after.gradient == fresh.gradient);
  ASSERT_EQ(after.triplets.size(), fresh.triplets.size());
  for (std::size_t k = 0; k < after.triplets.size(); ++k) ASSERT_EQ(after.triplets[k].value(), fresh.triplets[k].value()) << k;
}

TEST(BondGroups, SameBondsAndPinsAreNotRegrouped) {
  const Sediment s = small_sediment();
  BondGroups groups;
  groups.update(s.state);
  State copy = s.state;  // a Newton trial: the same bonds and the same shared pins
  groups.update(copy);
  EXPECT_EQ(groups.rebuilds(), 1);

  std::vector<char> last(copy.bonds.size(), 0);
  last.back() = 1;
  copy.bonds.remove_if_flagged(last);
  groups.update(copy);
  EXPECT_EQ(groups.rebuilds(), 2) << "one bond fewer";
  groups.update(s.state);
  EXPECT_EQ(groups.rebuilds(), 3) << "back to the original bonds";

  State turned = s.state;  // same bonds, every pin turned
  std::vector<Eigen::Vector3d> pins = turned.pins();
  for (Eigen::Vector3d& u : pins) u = Eigen::Vector3d(u.y(), u.z(), u.x());
  turned.set_pins(pins);
  groups.update(turned);
  EXPECT_EQ(groups.rebuilds(), 4) << "same bonds, other pins";
  EXPECT_TRUE(groups.pins().front().u_i == turned.pin(groups.pairs().front().i, groups.pins().front().p));
}

}  // namespace
}  // namespace oedo
