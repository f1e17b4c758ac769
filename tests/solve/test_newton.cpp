// minimize_newton on small hand-built problems: each must converge to Residual::relative <= 1e-10
// with a certified minimum (a free sphere pressed by both walls, bonded pairs, random clusters, a
// random frictionless packing with rattlers), and bad inputs must fail with a message saying where.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "oedo/energy/enthalpy.hpp"
#include "oedo/model/bond_pass.hpp"
#include "oedo/solve/blas_library.hpp"
#include "oedo/solve/newton.hpp"
#include "support/random_cluster.hpp"
#include "support/small_sediment.hpp"

namespace oedo {
namespace {

Model make_model(LoadingModel loading, BondMode bonds, BoxMode box = BoxMode::z) {
  Scene scene;
  scene.loading.model = loading;
  scene.loading.box = box;
  scene.bonds.mode = bonds;
  return Model::from_scene(scene);
}

State spheres(const std::vector<Eigen::Vector3d>& x, const Eigen::Vector3d& box, bool periodic_z) {
  State s;
  s.box.length = box;
  s.box.periodic_z = periodic_z;
  s.position = x;
  s.orientation.assign(x.size(), Eigen::Quaterniond::Identity());
  s.aggregate.assign(x.size(), 0);
  s.bonds = BondList(static_cast<int>(x.size()), 0);
  return s;
}

/// n_t random body-frame pins on every sphere (deterministic), bonds by a normal creation pass.
void add_random_pins_and_bonds(State& s, const Model& m, int n_t, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  s.pins_per_sphere = n_t;
  std::vector<Eigen::Vector3d> pins;
  for (int i = 0; i < s.size() * n_t; ++i) pins.push_back(testing::random_direction(rng));
  s.set_pins(std::move(pins));
  s.bonds = BondList(s.size(), n_t);
  create_bonds(s, m);
}

void expect_certified_minimum(const MinimizeSummary& r, double tolerance = 1e-10) {
  EXPECT_EQ(r.termination, Termination::converged) << r.message;
  EXPECT_LE(r.residual.relative, tolerance) << r.message;
  EXPECT_TRUE(r.certified) << r.message;
  EXPECT_EQ(r.negative_modes, 0) << r.message;
  EXPECT_GE(r.zero_modes, 3) << r.message;
  EXPECT_GT(r.seconds, 0.0);
}

TEST(Newton, FreeSphereBetweenWallsIsPressedByBoth) {
  const Model m = make_model(LoadingModel::piston, BondMode::none);
  State s = spheres({{1.0, 1.2, 0.5}}, {2.5, 2.5, 0.0}, false);
  s.has_walls = true;
  s.walls = {0.0, 1.3};  // touching the bottom, a gap of 0.3 above
  const double pressure = 0.1 * m.P_o;
  const DofMap dofs = DofMap::build(s, m);
  NewtonStatistics stats;
  const MinimizeSummary r = minimize_newton(s, dofs, Enthalpy(m, pressure), NewtonOptions{}, &stats);
  expect_certified_minimum(r);
  // Each wall carries P A through one contact of stiffness k_c (soft region, below the barrier).
  const double overlap = pressure * s.box.area() / m.k_c;
  ASSERT_LT(overlap, m.barrier_onset);
  EXPECT_NEAR(s.walls.height(), 2.0 * m.a - 2.0 * overlap, 1e-10);
  EXPECT_NEAR(s.position[0].z() - s.walls.bottom, m.a - overlap, 1e-10);
  EXPECT_EQ(stats.pinned_modes, 3);
  std::printf("[ newton ] free sphere: %d iterations, %d factorizations, %d analyses, %.2g s\n", r.iterations,
              stats.factorizations, stats.analyses, r.seconds);
}

TEST(Newton, TwoBondedSpheresInAFixedBox) {
  const Model m = make_model(LoadingModel::bulk, BondMode::permanent, BoxMode::fixed);
  State s = spheres({{1.0, 1.0, 1.0}, {1.6, 1.8, 1.0}}, {4.0, 4.0, 4.0}, true);
  add_random_pins_and_bonds(s, m, 200, 11);
  ASSERT_GT(s.bonds.size(), 20);
  const DofMap dofs = DofMap::build(s, m);
  ASSERT_EQ(dofs.rotating_spheres(), 2);
  NewtonStatistics stats;
  const MinimizeSummary r = minimize_newton(s, dofs, Enthalpy(m, 0.0), NewtonOptions{}, &stats);
  expect_certified_minimum(r);
  // The pair floats: its three rigid rotations are exact zero modes the LM shift must absorb.
  EXPECT_GE(stats.near_zero_modes, 3) << r.message;
  std::printf("[ newton ] bonded pair (%d bonds): %d iterations, %d factorizations, %.2g s\n", s.bonds.size(),
              r.iterations, stats.factorizations, r.seconds);
}

TEST(Newton, TwoBondedSpheresSideBySideUnderThePiston) {
  const Model m = make_model(LoadingModel::piston, BondMode::permanent);
  State s = spheres({{1.0, 1.0, 0.5}, {2.0, 1.0, 0.5}}, {3.5, 3.5, 0.0}, false);
  add_random_pins_and_bonds(s, m, 200, 5);
  ASSERT_GT(s.bonds.size(), 20);
  s.has_walls = true;
  s.walls = {0.0, 1.0};
  const DofMap dofs = DofMap::build(s, m);
  const MinimizeSummary r = minimize_newton(s, dofs, Enthalpy(m, 0.2 * m.P_o), NewtonOptions{});
  expect_certified_minimum(r);
  std::printf("[ newton ] bonded pair under piston: %d iterations, %.2g s\n", r.iterations, r.seconds);
}

struct ClusterCase {
  std::string name;
  LoadingModel loading;
  BoxMode box;
  double p;  // P / P_o
};
void PrintTo(const ClusterCase& c, std::ostream* os) { *os << c.name; }

class NewtonRandomCluster : public ::testing::TestWithParam<ClusterCase> {};

TEST_P(NewtonRandomCluster, ConvergesToACertifiedMinimum) {
  const ClusterCase& c = GetParam();
  const Model m = make_model(c.loading, BondMode::permanent, c.box);
  for (std::uint64_t seed : {1u, 2u, 3u, 4u, 5u}) {
    State s = testing::random_cluster(seed, m);
    const DofMap dofs = DofMap::build(s, m);
    NewtonStatistics stats;
    const MinimizeSummary r = minimize_newton(s, dofs, Enthalpy(m, c.p * m.P_o), NewtonOptions{}, &stats);
    SCOPED_TRACE(c.name + " seed " + std::to_string(seed));
    expect_certified_minimum(r);
    std::printf("[ newton ] %s seed %d: %d iterations, %d factorizations (%d not PD), %d analyses, %d rejected, "
                "%d infeasible, %d zero modes, %.2g s\n",
                c.name.c_str(), static_cast<int>(seed), r.iterations, stats.factorizations,
                stats.not_positive_definite, stats.analyses, stats.rejected_steps, stats.infeasible_trials,
                r.zero_modes, r.seconds);
  }
}

INSTANTIATE_TEST_SUITE_P(Loadings, NewtonRandomCluster,
                         // Only the piston: under slab or bulk loading these six spheres have no
                         // equilibrium (unbonded spheres leave the column; the box would shrink
                         // below the cluster's own size), so no solver could converge there.
                         ::testing::Values(ClusterCase{"piston", LoadingModel::piston, BoxMode::fixed, 0.1},
                                           ClusterCase{"piston_high", LoadingModel::piston, BoxMode::fixed, 3.0}),
                         [](const ::testing::TestParamInfo<ClusterCase>& info) { return info.param.name; });

TEST(Newton, ConjugateGradientStepsReachTheMinimumTheFactorizationReaches) {
  // NewtonOptions::linear = cg: inexact steps from conjugate gradients, no factorization but the
  // certification's; the same stop rule, so the same certified minimum from the same start.
  const Model m = make_model(LoadingModel::piston, BondMode::permanent, BoxMode::fixed);
  NewtonOptions cg;
  cg.linear = NewtonLinear::cg;
  for (const double p : {0.1, 3.0}) {
    for (std::uint64_t seed : {1u, 2u, 3u, 4u, 5u}) {
      State direct = testing::random_cluster(seed, m), inexact = direct;
      const DofMap dofs = DofMap::build(direct, m);
      const Enthalpy enthalpy(m, p * m.P_o);
      NewtonStatistics direct_stats, cg_stats;
      const MinimizeSummary a = minimize_newton(direct, dofs, enthalpy, NewtonOptions{}, &direct_stats);
      const MinimizeSummary b = minimize_newton(inexact, dofs, enthalpy, cg, &cg_stats);
      SCOPED_TRACE("P/P_o " + std::to_string(p) + " seed " + std::to_string(seed));
      expect_certified_minimum(a);
      expect_certified_minimum(b);
      EXPECT_GT(direct_stats.factorizations, 0);
      EXPECT_EQ(direct_stats.cg_solves, 0);
      EXPECT_EQ(cg_stats.factorizations, 0);
      EXPECT_GT(cg_stats.cg_solves, 0);
      EXPECT_GE(cg_stats.cg_iterations, cg_stats.cg_solves - cg_stats.not_positive_definite);
      EXPECT_NEAR(b.enthalpy, a.enthalpy, 1e-10 * std::abs(a.enthalpy));
      // No positions compared: these clusters are floppy (zero modes beyond the three
      // translations), so their minima form families; the next test compares an isolated one.
      std::printf("[ newton ] cg, P/P_o %.1f seed %d: %d iterations (factorizations: %d), %d CG solves, %ld CG "
                  "iterations\n",
                  p, static_cast<int>(seed), b.iterations, a.iterations, cg_stats.cg_solves, cg_stats.cg_iterations);
    }
  }
}

TEST(Newton, SpeculativeShiftsOnTwoThreadsRepeatTheOneAtATimeBits) {
  // With two threads each failed shift's successor is factorized beside it (ShiftSpeculation):
  // Newton must take the same shifts, steps and iterations as with one factorization at a time.
  if (!blas_allows_concurrent_calls()) GTEST_SKIP() << "this BLAS may not be called by two threads: " << blas_library();
  const Model m = make_model(LoadingModel::piston, BondMode::permanent, BoxMode::fixed);
  int spare = 0, not_positive_definite = 0;
  for (const double p : {0.1, 3.0}) {
    for (std::uint64_t seed : {1u, 2u, 3u, 4u, 5u}) {
      SCOPED_TRACE("P/P_o " + std::to_string(p) + " seed " + std::to_string(seed));
      State alone = testing::random_cluster(seed, m), beside = alone;
      const DofMap dofs = DofMap::build(alone, m);
      const Enthalpy enthalpy(m, p * m.P_o, 2);
      NewtonOptions one_at_a_time;
      one_at_a_time.speculative_shifts = false;
      NewtonStatistics a_stats, b_stats;
      const MinimizeSummary a = minimize_newton(alone, dofs, enthalpy, one_at_a_time, &a_stats);
      NewtonOptions speculating;
      speculating.speculative_shifts = true;
      const MinimizeSummary b = minimize_newton(beside, dofs, enthalpy, speculating, &b_stats);
      expect_certified_minimum(a);
      EXPECT_EQ(a_stats.spare_factorizations, 0);
      EXPECT_EQ(b.iterations, a.iterations);
      EXPECT_EQ(b_stats.factorizations, a_stats.factorizations);
      EXPECT_EQ(b_stats.not_positive_definite, a_stats.not_positive_definite);
      EXPECT_EQ(b.enthalpy, a.enthalpy);
      for (int i = 0; i < alone.size(); ++i) {
        EXPECT_EQ(beside.position[i], alone.position[i]) << "sphere " << i;
        EXPECT_EQ(beside.orientation[i].coeffs(), alone.orientation[i].coeffs()) << "sphere " << i;
      }
      EXPECT_EQ(beside.walls.bottom, alone.walls.bottom);
      EXPECT_EQ(beside.walls.top, alone.walls.top);
      spare += b_stats.spare_factorizations;
      not_positive_definite += b_stats.not_positive_definite;
    }
  }
  // The speculation ran, and some shifts failed, so some of its factorizations were the steps'.
  EXPECT_GT(spare, 0);
  EXPECT_GT(not_positive_definite, 0);
}

TEST(Newton, ConjugateGradientStepsReturnToAnIsolatedMinimum) {
  // A bonded sediment is rigid: its certified minimum has the three translations as its only zero
  // modes. Perturbed, Newton must find it again, the same point with either linear solver (the
  // pinned translations keep the perturbation's lateral shift alike in both).
  testing::SmallSediment sediment = testing::small_sediment();
  const Model& m = sediment.model;
  const DofMap dofs = DofMap::build(sediment.state, m);
  const Enthalpy enthalpy(m, 0.01 * m.P_o);
  NewtonOptions options;
  options.count_zero_modes = true;
  const MinimizeSummary first = minimize_newton(sediment.state, dofs, enthalpy, options);
  expect_certified_minimum(first);
  ASSERT_EQ(first.zero_modes, 3) << "not isolated: " << first.message;
  State direct = sediment.state;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> jitter(-1e-3, 1e-3);
  for (auto& x : direct.position) x += Eigen::Vector3d(jitter(rng), jitter(rng), jitter(rng));
  const State start = direct;
  const MinimizeSummary a = minimize_newton(direct, dofs, enthalpy, options);
  expect_certified_minimum(a);
  for (const NewtonLinear linear : {NewtonLinear::cg, NewtonLinear::automatic}) {
    const bool automatic = linear == NewtonLinear::automatic;
    SCOPED_TRACE(automatic ? "automatic" : "cg");
    State inexact = start;
    options.linear = linear;
    NewtonStatistics stats;
    const MinimizeSummary b = minimize_newton(inexact, dofs, enthalpy, options, &stats);
    expect_certified_minimum(b);
    EXPECT_EQ(b.zero_modes, 3);
    EXPECT_GT(stats.cg_solves, 0);
    if (automatic) {
      // 64 spheres: a factorization costs little, so CG meets its cap and hands over.
      EXPECT_EQ(stats.cg_fallbacks, 1);
      EXPECT_GT(stats.factorizations, 0);
    } else {
      EXPECT_EQ(stats.cg_fallbacks, 0);
      EXPECT_EQ(stats.factorizations, 0);
    }
    double apart = 0.0;
    for (int i = 0; i < direct.size(); ++i)
      apart = std::max(apart, (inexact.position[i] - direct.position[i]).norm());
    // The positions agree only to 5.6e-6 (cg) and 1.5e-4 (automatic) of the perturbation's 1e-3,
    // at tolerances 1e-10 to 1e-13 alike (measured): the loose sediment has a direction so soft
    // that forces at the tolerance leave it that free, and the enthalpy differs along it by rounding
    // alone. So the enthalpy is the sharp test, the positions only rule out another basin.
    EXPECT_LT(apart, 1e-3);
    EXPECT_NEAR(b.enthalpy, a.enthalpy, 1e-14 * std::abs(a.enthalpy));
    // And a second run repeats the first bit for bit.
    State again = start;
    minimize_newton(again, dofs, enthalpy, options);
    for (int i = 0; i < direct.size(); ++i) {
      ASSERT_EQ(again.position[i], inexact.position[i]) << "sphere " << i;
      ASSERT_EQ(again.orientation[i].coeffs(), inexact.orientation[i].coeffs()) << "sphere " << i;
    }
    std::printf("[ newton ] %s back to the sediment's minimum: %d iterations (factorizations alone: %d), %d CG "
                "solves, %ld CG iterations, %d factorizations, largest distance %.2g, enthalpies apart by %.2g\n",
                automatic ? "auto" : "cg", b.iterations, a.iterations, stats.cg_solves, stats.cg_iterations,
                stats.factorizations, apart, std::abs(b.enthalpy - a.enthalpy) / std::abs(a.enthalpy));
  }
}

TEST(Newton, ContactAtTheKinkDoesNotStallTheTrustRegion) {
  // Regression: this cluster's minimum has pair contacts at delta ~ 0, where the core law is only
  // C1. Each Newton step from one side of the kink landed on the other, was refused by the
  // residual test (energy differences at round-off) and the trust radius collapsed to 1e-14 at a
  // relative residual ~ 5e-7. Retrying with the refused trial's Hessian steps across the kink.
  const Model m = make_model(LoadingModel::piston, BondMode::permanent, BoxMode::fixed);
  State s = testing::random_cluster(12, m);
  const DofMap dofs = DofMap::build(s, m);
  NewtonStatistics stats;
  const MinimizeSummary r = minimize_newton(s, dofs, Enthalpy(m, 0.1 * m.P_o), NewtonOptions{}, &stats);
  expect_certified_minimum(r);
  std::printf("[ newton ] cluster at the kink: %d iterations, %d other-side steps, %d rejected\n", r.iterations,
              stats.other_side_steps, stats.rejected_steps);
}

/// Random sequential addition of n non-overlapping spheres in a periodic box of lateral side 3 at
/// volume fraction phi (tall enough that uniaxial compaction keeps L_z above the 4a the cell list needs).
State random_gas(int n, double phi, std::uint64_t seed, double a) {
  const double side = 3.0, height = n * 4.0 / 3.0 * std::numbers::pi * a * a * a / phi / (side * side);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  State s = spheres({}, Eigen::Vector3d(side, side, height), true);
  while (s.size() < n) {
    const Eigen::Vector3d x(side * uni(rng), side * uni(rng), height * uni(rng));
    bool free = true;
    for (const auto& y : s.position) free = free && s.box.minimum_image(x - y).norm() > 2.0 * a;
    if (free) s.position.push_back(x);
  }
  s.orientation.assign(n, Eigen::Quaterniond::Identity());
  s.aggregate.assign(n, 0);
  s.bonds = BondList(n, 0);
  return s;
}

TEST(Newton, RandomFrictionlessPackingWithRattlers) {
  // Seeds 4 and 6 end with a rattler (in one box mode each) on this build; the final packing is
  // path dependent, so the count is reported rather than required (test_newton_response.cpp has
  // a rattler by construction).
  for (std::uint64_t seed : {4u, 6u}) {
    for (BoxMode box : {BoxMode::iso, BoxMode::z}) {
      const Model m = make_model(LoadingModel::bulk, BondMode::none, box);
      State s = random_gas(30, 0.3, seed, m.a);
      const DofMap dofs = DofMap::build(s, m);
      NewtonStatistics stats;
      const MinimizeSummary r = minimize_newton(s, dofs, Enthalpy(m, 0.1 * m.P_o), NewtonOptions{}, &stats);
      SCOPED_TRACE("seed " + std::to_string(seed) + (box == BoxMode::iso ? " iso" : " z"));
      expect_certified_minimum(r);
      // Rattlers carry no contact: their three translations are zero rows of the Hessian.
      const Evaluation ev = Enthalpy(m, 0.1 * m.P_o).evaluate(s, dofs, Need::hessian);
      std::vector<int> touching(s.size(), 0);
      for (const auto& t : ev.triplets)
        if (t.row() != t.col() && t.row() < 3 * s.size() && t.col() < 3 * s.size())
          touching[t.row() / 3] = touching[t.col() / 3] = 1;
      int rattlers = 0;
      for (int k : touching) rattlers += k ? 0 : 1;
      EXPECT_GE(stats.near_zero_modes, 3 * rattlers) << r.message;
      const double phi = s.size() * 4.0 / 3.0 * std::numbers::pi * std::pow(m.a, 3) / s.box.length.prod();
      EXPECT_GT(phi, 0.5);
      std::printf("[ newton ] packing seed %d (box %s): phi %.3f, %d rattlers, %d zero modes, %d iterations, %d "
                  "factorizations, %d analyses, %.2g s\n",
                  static_cast<int>(seed), box == BoxMode::iso ? "iso" : "z", phi, rattlers, r.zero_modes,
                  r.iterations, stats.factorizations, stats.analyses, r.seconds);
    }
  }
}

TEST(Newton, ContactsClosingWithinThePatternMarginKeepTheSymbolicAnalysis) {
  // A sphere 0.05 above the bottom wall and 0.1 below the top one: the load closes both contacts
  // during the minimization (two spheres stacked would slide apart: an unstable column).
  const Model m = make_model(LoadingModel::piston, BondMode::none);
  State start = spheres({{1.2, 1.2, 0.55}}, {2.5, 2.5, 0.0}, false);
  start.has_walls = true;
  start.walls = {0.0, 1.15};
  const DofMap dofs = DofMap::build(start, m);
  const Enthalpy enthalpy(m, 0.1 * m.P_o);
  std::vector<State> ends;
  for (double margin : {0.0, 0.2}) {
    State s = start;
    NewtonOptions o;
    o.pattern_margin = margin;
    NewtonStatistics stats;
    const MinimizeSummary r = minimize_newton(s, dofs, enthalpy, o, &stats);
    expect_certified_minimum(r);
    if (margin == 0.0)
      EXPECT_GE(stats.analyses, 2) << "the pattern grows as the contacts close";
    else
      EXPECT_EQ(stats.analyses, 1) << "the contacts were reserved from the start";
    ends.push_back(s);
  }
  EXPECT_NEAR(ends[0].position[0].z() - ends[0].walls.bottom, ends[1].position[0].z() - ends[1].walls.bottom, 1e-12);
  EXPECT_NEAR(ends[0].walls.height(), ends[1].walls.height(), 1e-12);
}

TEST(Newton, InvalidOptionsNameTheField) {
  NewtonOptions o;
  o.max_shift = -1.0;
  std::string message;
  EXPECT_FALSE(o.is_valid(&message));
  EXPECT_NE(message.find("max_shift"), std::string::npos) << message;
  EXPECT_NE(message.find("-1"), std::string::npos) << message;
  EXPECT_TRUE(NewtonOptions{}.is_valid(&message)) << message;
  NewtonOptions margin;
  margin.pattern_margin = -0.5;
  EXPECT_FALSE(margin.is_valid(&message));
  EXPECT_NE(message.find("pattern_margin = -0.5"), std::string::npos) << message;

  const Model m = make_model(LoadingModel::piston, BondMode::none);
  State s = spheres({{1.0, 1.0, 0.5}}, {2.5, 2.5, 0.0}, false);
  s.has_walls = true;
  s.walls = {0.0, 1.0};
  const MinimizeSummary r = minimize_newton(s, DofMap::build(s, m), Enthalpy(m, m.P_o), o);
  EXPECT_EQ(r.termination, Termination::failure);
  EXPECT_NE(r.message.find("max_shift"), std::string::npos) << r.message;
}

TEST(Newton, NonFiniteStartFailsNamingTheSphere) {
  const Model m = make_model(LoadingModel::piston, BondMode::none);
  State s = spheres({{1.0, 1.0, 0.5}, {2.0, 1.0, 0.5}, {1.5, 2.0, 0.5}}, {3.0, 3.0, 0.0}, false);
  s.has_walls = true;
  s.walls = {0.0, 1.0};
  s.position[2].x() = std::numeric_limits<double>::quiet_NaN();
  const MinimizeSummary r = minimize_newton(s, DofMap::build(s, m), Enthalpy(m, m.P_o), NewtonOptions{});
  EXPECT_EQ(r.termination, Termination::failure);
  EXPECT_NE(r.message.find("sphere 2"), std::string::npos) << r.message;
}

TEST(Newton, NonFiniteEnergyFailsNamingTheTerm) {
  const Model m = make_model(LoadingModel::bulk, BondMode::permanent, BoxMode::fixed);
  State s = spheres({{1.0, 1.0, 1.0}, {2.0, 1.0, 1.0}}, {4.0, 4.0, 4.0}, true);
  add_random_pins_and_bonds(s, m, 200, 3);
  ASSERT_GT(s.bonds.size(), 0);
  const Bond b = s.bonds.bonds()[0];
  std::vector<Eigen::Vector3d> pins = s.pins();
  pins[static_cast<std::size_t>(b.i) * s.pins_per_sphere + b.p].x() = std::numeric_limits<double>::quiet_NaN();
  s.set_pins(std::move(pins));
  const MinimizeSummary r = minimize_newton(s, DofMap::build(s, m), Enthalpy(m, 0.0), NewtonOptions{});
  EXPECT_EQ(r.termination, Termination::failure);
  EXPECT_NE(r.message.find("bond energy"), std::string::npos) << r.message;
  EXPECT_EQ(r.negative_modes, -1);
  EXPECT_FALSE(r.certified);
}

TEST(Newton, InfeasibleStartFailsAndLeavesTheStateAlone) {
  const Model m = make_model(LoadingModel::piston, BondMode::none);
  State s = spheres({{1.0, 1.0, 0.5}, {1.0, 1.0 + 2.0 * m.a - 1.5 * m.delta_max, 0.5}}, {3.0, 3.0, 0.0}, false);
  s.has_walls = true;
  s.walls = {0.0, 1.0};
  const State before = s;
  const MinimizeSummary r = minimize_newton(s, DofMap::build(s, m), Enthalpy(m, m.P_o), NewtonOptions{});
  EXPECT_EQ(r.termination, Termination::failure);
  EXPECT_NE(r.message.find("infeasible"), std::string::npos) << r.message;
  EXPECT_EQ(s.position, before.position);
}

}  // namespace
}  // namespace oedo
