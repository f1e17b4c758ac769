// The core's Verlet list: an evaluation through a list built elsewhere equals, bit for bit, one
// through a list built at the state itself, and equals the cell-list path up to summation order;
// the list is searched anew only when a pair could have come into contact unseen.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "oedo/energy/contact_list.hpp"
#include "oedo/energy/enthalpy.hpp"
#include "oedo/energy/terms.hpp"

namespace oedo {
namespace {

struct Soup {
  Model model;
  State state;
};

/// A dense frictionless bulk soup (phi ~ 0.5, random overlaps): most spheres touch several others.
Soup random_soup(std::uint64_t seed, BoxMode box_mode) {
  Scene scene;
  scene.loading.model = LoadingModel::bulk;
  scene.loading.box = box_mode;
  scene.bonds.mode = BondMode::none;
  scene.core.hard_limit = false;
  Soup s{Model::from_scene(scene), {}};
  s.state.box.length = Eigen::Vector3d(5.0, 5.5, 6.0);
  s.state.box.periodic_z = true;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  for (int i = 0; i < 160; ++i)
    s.state.position.emplace_back(5.0 * uni(rng), 5.5 * uni(rng), 6.0 * uni(rng));
  s.state.orientation.assign(s.state.position.size(), Eigen::Quaterniond::Identity());
  s.state.aggregate.assign(s.state.position.size(), 0);
  return s;
}

void move(State& state, double amplitude, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (auto& x : state.position) {
    Eigen::Vector3d u(uni(rng), uni(rng), uni(rng));
    x += amplitude * u.normalized() * std::abs(uni(rng));
  }
}

void expect_same(const Evaluation& a, const Evaluation& b) {
  EXPECT_EQ(a.energy.core, b.energy.core);
  EXPECT_EQ(a.contacts, b.contacts);
  ASSERT_EQ(a.gradient.size(), b.gradient.size());
  EXPECT_TRUE(a.gradient == b.gradient);
  ASSERT_EQ(a.triplets.size(), b.triplets.size());
  for (std::size_t k = 0; k < a.triplets.size(); ++k) {
    EXPECT_EQ(a.triplets[k].row(), b.triplets[k].row());
    EXPECT_EQ(a.triplets[k].value(), b.triplets[k].value());
  }
}

TEST(ContactList, ReusedListGivesTheSameEvaluationAsAFreshOne) {
  for (BoxMode mode : {BoxMode::fixed, BoxMode::iso}) {
    Soup s = random_soup(3, mode);
    const DofMap dofs = DofMap::build(s.state, s.model);
    const Enthalpy kept(s.model, 1.0);
    kept.evaluate(s.state, dofs, Need::hessian);
    EXPECT_EQ(kept.contact_searches(), 1);

    // Moves below skin / 2 keep the list: same contacts, same bits as a list made on the spot.
    const double skin = Enthalpy::kContactSkin * 2.0 * s.model.a;
    move(s.state, 0.45 * skin, 11);
    const Evaluation reused = kept.evaluate(s.state, dofs, Need::hessian);
    EXPECT_EQ(kept.contact_searches(), 1);
    expect_same(reused, Enthalpy(s.model, 1.0).evaluate(s.state, dofs, Need::hessian));

    // A large move forces a new search, and still agrees.
    move(s.state, 3.0 * skin, 12);
    const Evaluation moved = kept.evaluate(s.state, dofs, Need::hessian);
    EXPECT_EQ(kept.contact_searches(), 2);
    expect_same(moved, Enthalpy(s.model, 1.0).evaluate(s.state, dofs, Need::hessian));
  }
}

// The list keeps each pair's periodic image from its search, so a state whose positions come
// wrapped (a sphere moved by whole periods) must force a new search, not reuse stale images.
TEST(ContactList, ASphereMovedByAPeriodForcesANewSearch) {
  for (BoxMode mode : {BoxMode::fixed, BoxMode::iso}) {
    Soup s = random_soup(6, mode);
    const DofMap dofs = DofMap::build(s.state, s.model);
    const Enthalpy kept(s.model, 1.0);
    const Evaluation before = kept.evaluate(s.state, dofs, Need::hessian);
    ASSERT_GT(before.contacts, 100);
    for (int i = 0; i < 40; ++i)
      s.state.position[i] += Eigen::Vector3d(i % 3 == 0 ? s.state.box.length.x() : 0.0,
                                             i % 3 == 1 ? -2.0 * s.state.box.length.y() : 0.0,
                                             i % 3 == 2 ? s.state.box.length.z() : 0.0);
    const Evaluation wrapped = kept.evaluate(s.state, dofs, Need::hessian);
    EXPECT_EQ(kept.contact_searches(), 2);
    EXPECT_EQ(wrapped.contacts, before.contacts);
    expect_same(wrapped, Enthalpy(s.model, 1.0).evaluate(s.state, dofs, Need::hessian));
  }
}

TEST(ContactList, AnAffineSqueezeBeyondTheSkinForcesANewSearch) {
  Soup s = random_soup(4, BoxMode::iso);
  const DofMap dofs = DofMap::build(s.state, s.model);
  const Enthalpy kept(s.model, 1.0);
  kept.evaluate(s.state, dofs, Need::gradient);
  // (2a + skin) s >= 2a holds down to s = 1 / 1.2: a 5 % squeeze keeps the list, 20 % does not.
  auto squeeze = [&](double factor) {
    s.state.box.length *= factor;
    for (auto& x : s.state.position) x *= factor;
  };
  squeeze(0.95);
  expect_same(kept.evaluate(s.state, dofs, Need::gradient), Enthalpy(s.model, 1.0).evaluate(s.state, dofs, Need::gradient));
  EXPECT_EQ(kept.contact_searches(), 1);
  squeeze(0.85);
  expect_same(kept.evaluate(s.state, dofs, Need::gradient), Enthalpy(s.model, 1.0).evaluate(s.state, dofs, Need::gradient));
  EXPECT_EQ(kept.contact_searches(), 2);
}

TEST(ContactList, AgreesWithTheCellListUpToSummationOrder) {
  Soup s = random_soup(5, BoxMode::z);
  const DofMap dofs = DofMap::build(s.state, s.model);
  Assembly direct(dofs.size, Need::gradient);
  const CoreResult cells = add_core_energy(s.state, dofs, s.model, direct);
  add_load_energy(s.state, dofs, s.model, 1.0, direct);  // the enthalpy's P V acts on the box strain
  const Evaluation listed = Enthalpy(s.model, 1.0).evaluate(s.state, dofs, Need::gradient);
  ASSERT_GT(cells.contacts, 100);
  EXPECT_EQ(listed.contacts, cells.contacts);
  EXPECT_NEAR(listed.energy.core, cells.energy, 1e-13 * cells.energy);
  EXPECT_LE((listed.gradient - direct.gradient).cwiseAbs().maxCoeff(), 1e-13 * direct.gradient.cwiseAbs().maxCoeff());
}

// The core loop with and without its branch on contact (CoreLoop) must add the same numbers: the
// candidates apart contribute exact zeros to the energy, the gradient, the largest overlap and
// the contact count. With the hard limit on, so that overlaps past the barrier's onset take the
// barrier law in both loops; threads split the list the same way for both.
TEST(ContactList, TheLoopWithoutTheContactBranchAddsTheSameBits) {
  for (bool hard_limit : {false, true})
    for (int threads : {1, 2})
      for (Need need : {Need::value, Need::gradient}) {
        Soup s = random_soup(7, BoxMode::fixed);
        s.model.hard_limit = hard_limit;
        if (hard_limit) {  // no overlap at or past the limit (spheres dropped), some past the barrier's onset
          std::vector<Eigen::Vector3d> kept;
          for (const Eigen::Vector3d& x : s.state.position) {
            bool fits = true;
            for (const Eigen::Vector3d& y : kept)
              fits = fits && 2.0 * s.model.a - s.state.box.minimum_image(x - y).norm() < 0.9 * s.model.delta_max;
            if (fits) kept.push_back(x);
          }
          s.state.position = kept;
          s.state.orientation.assign(kept.size(), Eigen::Quaterniond::Identity());
          s.state.aggregate.assign(kept.size(), 0);
        }
        const DofMap dofs = DofMap::build(s.state, s.model);
        ASSERT_LT(dofs.box_strain, 0);  // the plain path: no strain, no Hessian
        ContactList list(2.0 * s.model.a, 0.2);
        const std::vector<CandidatePair>& candidates = list.candidates(s.state);
        Assembly with(dofs.size, need), without(dofs.size, need);
        const CoreResult a = add_core_energy(s.state, dofs, s.model, with, &candidates, threads, CoreLoop::branching);
        const CoreResult b =
            add_core_energy(s.state, dofs, s.model, without, &candidates, threads, CoreLoop::branchless);
        const std::string what = "hard limit " + std::to_string(hard_limit) + ", threads " + std::to_string(threads);
        ASSERT_GT(a.contacts, hard_limit ? 3 : 20) << what;
        ASSERT_LT(a.contacts, static_cast<int>(candidates.size())) << what << ": no candidate apart";
        EXPECT_TRUE(std::isfinite(a.energy)) << what;
        if (hard_limit) {
          EXPECT_GT(a.max_overlap, s.model.barrier_onset) << what;
        }
        EXPECT_EQ(a.energy, b.energy) << what;
        EXPECT_EQ(a.max_overlap, b.max_overlap) << what;
        EXPECT_EQ(a.contacts, b.contacts) << what;
        EXPECT_TRUE(with.gradient == without.gradient) << what;
      }
}

// The branch is left in where the predictor can foresee it: short lists, and lists of which nearly
// all or nearly none of the candidates touch.
TEST(ContactList, TheBranchlessLoopIsChosenOnlyWhereTheBranchIsACoinToss) {
  const std::size_t long_list = 2 * kBranchlessCandidates;
  EXPECT_EQ(core_loop_for(long_list, -1), CoreLoop::branching);  // nothing known yet
  EXPECT_EQ(core_loop_for(kBranchlessCandidates - 1, static_cast<int>(kBranchlessCandidates / 2)), CoreLoop::branching);
  EXPECT_EQ(core_loop_for(long_list, static_cast<int>(0.62 * long_list)), CoreLoop::branchless);
  EXPECT_EQ(core_loop_for(long_list, static_cast<int>(0.05 * long_list)), CoreLoop::branching);
  EXPECT_EQ(core_loop_for(long_list, static_cast<int>(0.95 * long_list)), CoreLoop::branching);
}

}  // namespace
}  // namespace oedo
