// Enthalpy::barrier_contacts: exactly the pairs and wall contacts past the barrier's onset, each
// with the barrier law's force and curvature at its overlap, and the gradient of its overlap over
// the dofs (checked as the gradient of the barrier energy they imply, against central finite
// differences: translations, piston walls, the bulk box strain, across periodic faces).
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "oedo/energy/core_law.hpp"
#include "oedo/energy/enthalpy.hpp"
#include "oedo/energy/terms.hpp"
#include "support/finite_difference.hpp"
#include "support/random_cluster.hpp"

namespace oedo {
namespace {

Model model_for(LoadingModel loading, BoxMode box) {
  Scene scene;
  scene.bonds.mode = BondMode::none;
  scene.loading.model = loading;
  scene.loading.box = box;
  Model m = Model::from_scene(scene);
  // Most of random_cluster's overlaps (0.004-0.04) then lie in the barrier.
  m.barrier_onset = 0.01;
  return m;
}

/// The barrier's share of the core and wall energy, with its gradient from the contacts' data.
testing::EnergyFunction barrier_energy(const Model& m, const DofMap& dofs) {
  return [=](const State& s, Assembly& out) {
    double energy = 0.0;
    for (const BarrierContact& c : Enthalpy(m, 0.0).barrier_contacts(s, dofs)) {
      energy += barrier_law(c.overlap, m).value;
      if (out.need == Need::value) continue;
      for (int k = 0; k < c.terms; ++k) out.add_gradient(c.dof[k], c.force * c.weight[k]);
    }
    return energy;
  };
}

struct Case {
  std::string name;
  LoadingModel loading;
  BoxMode box;
};
void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

class BarrierContacts : public ::testing::TestWithParam<Case> {};

TEST_P(BarrierContacts, AreTheContactsPastTheOnsetWithTheBarrierLaw) {
  const Model m = model_for(GetParam().loading, GetParam().box);
  int seen = 0;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const State s = testing::random_cluster(seed, m, 8);
    const DofMap dofs = DofMap::build(s, m);
    const long long n = s.size();
    std::set<long long> want, got;
    for (int i = 0; i < s.size(); ++i) {
      for (int j = i + 1; j < s.size(); ++j)
        if (2 * m.a - s.box.minimum_image(s.position[j] - s.position[i]).norm() > m.barrier_onset)
          want.insert(i * (n + 2) + j);
      if (s.has_walls && m.a - (s.position[i].z() - s.walls.bottom) > m.barrier_onset) want.insert(i * (n + 2) + n);
      if (s.has_walls && m.a - (s.walls.top - s.position[i].z()) > m.barrier_onset) want.insert(i * (n + 2) + n + 1);
    }
    for (const BarrierContact& c : Enthalpy(m, 0.0).barrier_contacts(s, dofs)) {
      got.insert(c.key);
      const ScalarLaw law = barrier_law(c.overlap, m);
      EXPECT_EQ(c.force, law.d1);
      EXPECT_EQ(c.curvature, law.d2);
      EXPECT_GT(c.force, 0.0);
      EXPECT_GT(c.curvature, 0.0);
    }
    EXPECT_TRUE(got == want) << "seed " << seed << ": " << got.size() << " contacts against " << want.size();
    seen += static_cast<int>(want.size());
  }
  EXPECT_GT(seen, 3) << "the check would be vacuous";
}

// Tied to the terms themselves, not to a copy of their geometry: the barrier energy of the listed
// contacts is what the core and wall terms lose when the hard limit is switched off.
TEST_P(BarrierContacts, CarryTheBarrierEnergyOfTheCoreAndWallTerms) {
  const Model m = model_for(GetParam().loading, GetParam().box);
  Model soft = m;
  soft.hard_limit = false;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const State s = testing::random_cluster(seed, m, 8);
    const DofMap dofs = DofMap::build(s, m);
    auto core_and_walls = [&](const Model& model) {
      Assembly none(dofs.size, Need::value);
      return add_core_energy(s, dofs, model, none).energy + add_wall_energy(s, dofs, model, none).energy;
    };
    double listed = 0.0;
    for (const BarrierContact& c : Enthalpy(m, 0.0).barrier_contacts(s, dofs)) listed += barrier_law(c.overlap, m).value;
    const double barrier = core_and_walls(m) - core_and_walls(soft);
    ASSERT_GT(barrier, 0.0) << "no contact in the barrier: the check would be vacuous";
    EXPECT_NEAR(listed, barrier, 1e-12 * barrier) << GetParam().name << " seed " << seed;
  }
}

TEST_P(BarrierContacts, OverlapGradientsMatchFiniteDifferences) {
  const Model m = model_for(GetParam().loading, GetParam().box);
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const State s = testing::random_cluster(seed, m, 8);
    const DofMap dofs = DofMap::build(s, m);
    const testing::SweepResult r = testing::sweep_gradient(barrier_energy(m, dofs), s, dofs, {1e-3, 1e-4, 1e-5, 1e-6});
    const std::string what = GetParam().name + " seed " + std::to_string(seed);
    ASSERT_GT(r.scale, 1e-3) << what << ": no barrier force, the check would be vacuous";
    EXPECT_LT(r.best(), 1e-6 * std::max(1.0, r.scale)) << what;
    if (r.error[0] > 1e-7 * r.scale) {
      EXPECT_LT(r.error[1], 0.05 * r.error[0]) << what << ": not O(h^2)";
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Loadings, BarrierContacts,
                         ::testing::Values(Case{"piston", LoadingModel::piston, BoxMode::fixed},
                                           Case{"bulk_iso", LoadingModel::bulk, BoxMode::iso},
                                           Case{"bulk_z", LoadingModel::bulk, BoxMode::z}),
                         [](const auto& info) { return info.param.name; });

TEST(BarrierContacts, NoneWithoutTheHardLimit) {
  Model m = model_for(LoadingModel::piston, BoxMode::fixed);
  const State s = testing::random_cluster(1, m, 8);
  const DofMap dofs = DofMap::build(s, m);
  ASSERT_FALSE(Enthalpy(m, 0.0).barrier_contacts(s, dofs).empty());
  m.hard_limit = false;
  EXPECT_TRUE(Enthalpy(m, 0.0).barrier_contacts(s, dofs).empty());
}

}  // namespace
}  // namespace oedo
