// L-BFGS (NLopt) on small random configurations of every loading model: it must reach the
// relative residual it is asked for and say converged, never claim a convergence it did not reach
// (budget, stall), and never hand back a state past the core's hard limit.
#include <gtest/gtest.h>

#include <cstdio>
#include <numeric>

#include "oedo/solve/lbfgs.hpp"
#include "support/random_cluster.hpp"

namespace oedo {
namespace {

Model model_for(LoadingModel loading, BoxMode box = BoxMode::fixed) {
  Scene scene;
  scene.loading.model = loading;
  scene.loading.box = box;
  return Model::from_scene(scene);
}

// Measured afresh from the returned state, independently of what the solver reports.
Residual residual_of(const State& s, const Model& m, double pressure) {
  const DofMap dofs = DofMap::build(s, m);
  const Evaluation ev = Enthalpy(m, pressure).evaluate(s, dofs, Need::gradient);
  EXPECT_TRUE(ev.feasible);
  return measure_residual(ev.gradient, dofs, residual_scales(s, m, pressure));
}

void expect_feasible(const State& s, const Model& m) {
  const Evaluation ev = Enthalpy(m, 0.0).evaluate(s, DofMap::build(s, m), Need::value);
  EXPECT_TRUE(ev.feasible);
  EXPECT_LT(ev.max_overlap, m.delta_max);
}

// Under the slab load an unbonded sphere can be pushed away for ever (no minimum exists); with
// every sphere in one bonded network the load, whose net force is zero, is bounded by the springs.
bool bonded_network(const State& s) {
  std::vector<int> root(s.size());
  std::iota(root.begin(), root.end(), 0);
  auto find = [&](int i) {
    while (root[i] != i) i = root[i] = root[root[i]];
    return i;
  };
  for (const Bond& b : s.bonds.bonds()) root[find(b.i)] = find(b.j);
  for (int i = 1; i < s.size(); ++i)
    if (find(i) != find(0)) return false;
  return true;
}

LbfgsStatistics expect_converges(State s, const Model& m, double pressure, const std::string& what,
                                 const LbfgsOptions& options = {}) {
  const DofMap dofs = DofMap::build(s, m);
  LbfgsStatistics stats;
  const MinimizeSummary r = minimize_lbfgs(s, dofs, Enthalpy(m, pressure), options, &stats);
  EXPECT_EQ(r.termination, Termination::converged) << what << ": " << r.message;
  EXPECT_LE(r.residual.relative, options.tolerance) << what;
  EXPECT_LE(residual_of(s, m, pressure).relative, options.tolerance) << what;
  EXPECT_GT(r.evaluations, 1) << what;
  EXPECT_LE(r.evaluations, options.max_evaluations + 1) << what;
  EXPECT_FALSE(stats.nlopt_codes.empty()) << what;
  expect_feasible(s, m);
  return stats;
}

TEST(LbfgsConverges, PistonRandomClusters) {
  const Model m = model_for(LoadingModel::piston);
  for (double p : {0.1, 3.0})
    for (std::uint64_t seed : {1u, 2u, 3u, 4u, 5u})
      expect_converges(testing::random_cluster(seed, m), m, p * m.P_o,
                       "piston P/P_o " + std::to_string(p) + " seed " + std::to_string(seed));
}

TEST(LbfgsConverges, SlabRandomClusters) {
  const Model m = model_for(LoadingModel::slab);
  int tested = 0;
  for (std::uint64_t seed = 1; seed < 60 && tested < 4; ++seed) {
    const State s = testing::random_cluster(seed, m);
    if (!bonded_network(s)) continue;
    ++tested;
    for (double p : {0.1, 3.0})
      expect_converges(s, m, p * m.P_o, "slab P/P_o " + std::to_string(p) + " seed " + std::to_string(seed));
  }
  EXPECT_EQ(tested, 4);
}

// A bulk box with its strain free jams against the periodic images; it must stay above what
// the model represents: L > 4a for the core's neighbour search, and more than twice the
// separation of any bonded pair (1.25 to 1.5 at rest), or the minimum image of a bond jumps. Hence
// frictionless spheres for the free box (16 jam near L = 2.4) and bonds only in a fixed box.
TEST(LbfgsConverges, BulkIsoFrictionlessRandomClusters) {
  Model m = model_for(LoadingModel::bulk, BoxMode::iso);
  m.bond_mode = BondMode::none;
  for (std::uint64_t seed : {1u, 2u, 3u, 4u}) {
    State s = testing::random_cluster(seed, m, 16);
    s.bonds = BondList(s.size(), s.pins_per_sphere);
    expect_converges(s, m, 0.1 * m.P_o, "bulk iso seed " + std::to_string(seed));
  }
}

TEST(LbfgsConverges, BulkFixedBoxBondedRandomClusters) {
  const Model m = model_for(LoadingModel::bulk, BoxMode::fixed);
  for (std::uint64_t seed : {1u, 2u, 3u, 4u})
    expect_converges(testing::random_cluster(seed, m), m, m.P_o, "bulk fixed seed " + std::to_string(seed));
}

// The Hessian preconditioner (LbfgsOptions::precondition_every) on the same clusters: the same
// convergence guarantees, with the preconditioner factorized and, every few iterations, refreshed.
TEST(LbfgsPreconditioned, ConvergesOnEveryLoadingModel) {
  LbfgsOptions options;
  options.precondition_every = 5;
  int refreshes = 0;
  for (LoadingModel loading : {LoadingModel::piston, LoadingModel::bulk}) {
    const Model m = model_for(loading);
    for (double p : {0.1, 3.0})
      for (std::uint64_t seed : {1u, 2u, 3u}) {
        const std::string what = std::string(loading == LoadingModel::piston ? "piston" : "bulk fixed") +
                                 " P/P_o " + std::to_string(p) + " seed " + std::to_string(seed);
        const LbfgsStatistics stats = expect_converges(testing::random_cluster(seed, m), m, p * m.P_o, what, options);
        EXPECT_GT(stats.factorizations, 0) << what;
        refreshes += stats.refreshes;
      }
  }
  EXPECT_GT(refreshes, 0) << "no run lasted past precondition_every: the refresh path is untested";
  Model iso = model_for(LoadingModel::bulk, BoxMode::iso);
  iso.bond_mode = BondMode::none;
  for (std::uint64_t seed : {1u, 2u}) {
    State s = testing::random_cluster(seed, iso, 16);
    s.bonds = BondList(s.size(), s.pins_per_sphere);
    expect_converges(s, iso, 0.1 * iso.P_o, "bulk iso seed " + std::to_string(seed), options);
  }
}

TEST(LbfgsLimits, TinyBudgetReportsMaxIterations) {
  const Model m = model_for(LoadingModel::piston);
  State s = testing::random_cluster(1, m);
  LbfgsOptions options;
  options.max_evaluations = 15;
  const MinimizeSummary r = minimize_lbfgs(s, DofMap::build(s, m), Enthalpy(m, m.P_o), options);
  EXPECT_EQ(r.termination, Termination::max_iterations) << r.message;
  EXPECT_GT(r.residual.relative, options.tolerance);
  EXPECT_NE(r.message.find("budget"), std::string::npos) << r.message;
  expect_feasible(s, m);
}

// The budget is a bound, not a hint: NLopt's L-BFGS can call the objective once more than its
// maxeval (the LBFGS approach's test spent 196 of 195 on one path), so the callback enforces it.
// Every budget from 2 to 120 on three clusters: at most the budget plus the one evaluation of the
// returned state.
TEST(LbfgsLimits, NoBudgetIsOverspent) {
  const Model m = model_for(LoadingModel::piston);
  int capped = 0;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const State start = testing::random_cluster(seed, m);
    const DofMap dofs = DofMap::build(start, m);
    for (int budget = 2; budget <= 120; ++budget) {
      State s = start;
      LbfgsOptions options;
      options.max_evaluations = budget;
      const MinimizeSummary r = minimize_lbfgs(s, dofs, Enthalpy(m, 3.0 * m.P_o), options);
      ASSERT_LE(r.evaluations, budget + 1) << "seed " << seed << ": " << r.message;
      capped += r.termination == Termination::max_iterations;
    }
  }
  EXPECT_GT(capped, 100);  // most budgets do bind: the bound is exercised
}

// With plain energy differences NLopt's line search loses the decrease in round-off near 1e-7:
// the solver must say stalled, name NLopt's code, and keep the best state it reached.
TEST(LbfgsLimits, RoundOffStallIsReportedNotConverged) {
  const Model m = model_for(LoadingModel::piston);
  for (std::uint64_t seed : {1u, 2u}) {
    State s = testing::random_cluster(seed, m);
    const double start = residual_of(s, m, m.P_o).relative;
    LbfgsOptions options;
    options.gradient_differences = false;
    const MinimizeSummary r = minimize_lbfgs(s, DofMap::build(s, m), Enthalpy(m, m.P_o), options);
    EXPECT_EQ(r.termination, Termination::stalled) << r.message;
    EXPECT_GT(r.residual.relative, options.tolerance);
    EXPECT_LT(r.residual.relative, 1e-3 * start);
    EXPECT_NE(r.message.find("NLOPT_"), std::string::npos) << r.message;
    EXPECT_DOUBLE_EQ(residual_of(s, m, m.P_o).relative, r.residual.relative);
  }
}

// The tolerance must not choose the path (LbfgsObjective's kappa, a power of two): from one start a
// tighter tolerance goes further along the looser one's path, so stopped after the evaluations
// the looser one took it stands where that one ended, bit for bit. With kappa = 1e-7 / tolerance
// (before session 21) the test fails: the positions differ.
TEST(LbfgsPath, ATighterToleranceContinuesTheSamePath) {
  const Model m = model_for(LoadingModel::piston);
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const State start = testing::random_cluster(seed, m);
    const DofMap dofs = DofMap::build(start, m);
    const Enthalpy enthalpy(m, 3.0 * m.P_o);
    LbfgsOptions loose;
    loose.tolerance = 1e-9;
    State a = start;
    const MinimizeSummary ra = minimize_lbfgs(a, dofs, enthalpy, loose);
    ASSERT_EQ(ra.termination, Termination::converged) << "seed " << seed << ": " << ra.message;
    LbfgsOptions tight = loose;
    tight.tolerance = loose.tolerance / 100.0;
    State b = start;
    const MinimizeSummary rb = minimize_lbfgs(b, dofs, enthalpy, tight);
    ASSERT_EQ(rb.termination, Termination::converged) << "seed " << seed << ": " << rb.message;
    EXPECT_GT(rb.evaluations, ra.evaluations) << "seed " << seed;
    // The budget counts NLopt's evaluations; the summary adds the one of the start.
    tight.max_evaluations = ra.evaluations - 1;
    State c = start;
    const MinimizeSummary rc = minimize_lbfgs(c, dofs, enthalpy, tight);
    EXPECT_EQ(rc.evaluations, ra.evaluations) << "seed " << seed << ": " << rc.message;
    EXPECT_EQ(c.position, a.position) << "seed " << seed;
    EXPECT_EQ(c.orientation.size(), a.orientation.size());
    for (std::size_t i = 0; i < a.orientation.size(); ++i)
      EXPECT_EQ(c.orientation[i].coeffs(), a.orientation[i].coeffs()) << "seed " << seed << " sphere " << i;
    EXPECT_EQ(c.walls.top, a.walls.top) << "seed " << seed;
    EXPECT_EQ(c.walls.bottom, a.walls.bottom) << "seed " << seed;
  }
}

// Overlaps drawn just below the hard limit under a pressure that pushes them into it: line-search
// trials past the limit happen and must be backed off, and the result stays feasible.
TEST(LbfgsHardLimit, StartNearTheLimitNeverReturnsInfeasible) {
  const Model m = model_for(LoadingModel::piston);
  int refused = 0;
  for (std::uint64_t seed : {1u, 2u, 3u, 4u}) {
    State s = testing::random_cluster(seed, m, 6, 0.044, 0.049);
    // random_cluster presses the top wall in by more than this; keep both walls just inside.
    double lo = s.position[0].z(), hi = lo;
    for (const auto& x : s.position) {
      lo = std::min(lo, x.z());
      hi = std::max(hi, x.z());
    }
    s.walls = {lo - m.a + 0.046, hi + m.a - 0.046};
    expect_feasible(s, m);
    const double pressure = 20.0 * m.P_o;
    LbfgsStatistics stats;
    const MinimizeSummary r = minimize_lbfgs(s, DofMap::build(s, m), Enthalpy(m, pressure), LbfgsOptions{}, &stats);
    refused += stats.infeasible_trials;
    EXPECT_EQ(r.termination, Termination::converged) << "seed " << seed << ": " << r.message;
    expect_feasible(s, m);
    EXPECT_LE(residual_of(s, m, pressure).relative, 1e-10);
  }
  EXPECT_GT(refused, 0) << "no trial crossed the limit: the back-off was not exercised";
}

TEST(LbfgsHardLimit, InfeasibleStartFailsAndLeavesTheState) {
  const Model m = model_for(LoadingModel::piston);
  State s = testing::random_cluster(1, m);
  // Push sphere 1 into its parent past delta_max.
  const Eigen::Vector3d d = s.box.minimum_image(s.position[1] - s.position[0]);
  s.position[1] = s.position[0] + d.normalized() * (2 * m.a - 1.2 * m.delta_max);
  const State before = s;
  const MinimizeSummary r = minimize_lbfgs(s, DofMap::build(s, m), Enthalpy(m, m.P_o), LbfgsOptions{});
  EXPECT_EQ(r.termination, Termination::failure);
  EXPECT_NE(r.message.find("infeasible"), std::string::npos) << r.message;
  EXPECT_EQ(s.position, before.position);
}

TEST(LbfgsHardLimit, AStartAHairFromTheLimitRescalesOrStopsWhereTheCallerAsks) {
  const Model m = model_for(LoadingModel::piston);
  State s = testing::random_cluster(1, m);
  // Sphere 1 pressed into its parent to 1e-9 of the hard limit: the barrier's curvature there is
  // k_c s0^2 / s^2 ~ 1e15 k_c.
  const Eigen::Vector3d d = s.box.minimum_image(s.position[1] - s.position[0]);
  s.position[1] = s.position[0] + d.normalized() * (2 * m.a - m.delta_max + 1e-9);
  expect_feasible(s, m);
  const State before = s;
  LbfgsOptions o;
  o.max_barrier_stiffening = 1e10;
  const DofMap dofs = DofMap::build(s, m);
  const MinimizeSummary r = minimize_lbfgs(s, dofs, Enthalpy(m, m.P_o), o);
  EXPECT_EQ(r.termination, Termination::stalled) << r.message;
  EXPECT_NE(r.message.find("max_barrier_stiffening"), std::string::npos) << r.message;
  EXPECT_EQ(s.position, before.position) << "no run was started";
  // Without the stop (the default) the same start is minimized, rescaling as the pair backs off
  // (with one scale throughout, 200000 evaluations left the relative residual at 5).
  State t = before;
  LbfgsStatistics stats;
  const MinimizeSummary all = minimize_lbfgs(t, dofs, Enthalpy(m, m.P_o), LbfgsOptions{}, &stats);
  EXPECT_EQ(all.termination, Termination::converged) << all.message;
  EXPECT_GT(stats.rescales, 0);
  EXPECT_LT(all.evaluations, 20000) << all.message;
  std::printf("[ lbfgs ] pair 1e-9 from the limit: %d evaluations, %d rescales\n", all.evaluations, stats.rescales);
  o.max_barrier_stiffening = 0.5;
  std::string why;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("max_barrier_stiffening = 0.5"), std::string::npos) << why;
}

TEST(LbfgsOptionsValidation, NamesTheField) {
  LbfgsOptions o;
  std::string why;
  EXPECT_TRUE(o.is_valid(&why));
  o.memory = 0;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("memory"), std::string::npos);
  o = {};
  o.tolerance = -1;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("tolerance"), std::string::npos);
  o = {};
  o.precondition_every = -1;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("precondition_every"), std::string::npos);
}

}  // namespace
}  // namespace oedo
