// L-BFGS, driven by each library (oedo's own, LBFGSpp, NLopt), on small random configurations of every loading
// model: it must reach the relative residual it is asked for and say converged, never claim a
// convergence it did not reach (budget, stall), and never hand back a state past the core's hard
// limit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>
#include <vector>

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
  EXPECT_FALSE(stats.run_codes.empty()) << what;
  expect_feasible(s, m);
  return stats;
}

// Every test below runs once per library.
class EachLibrary : public ::testing::TestWithParam<LbfgsLibrary> {
 protected:
  LbfgsOptions options() const {
    LbfgsOptions o;
    o.library = GetParam();
    return o;
  }
};
std::string library_name(const ::testing::TestParamInfo<LbfgsLibrary>& info) {
  return info.param == LbfgsLibrary::nlopt ? "NLopt" : info.param == LbfgsLibrary::oedo ? "oedo" : "LBFGSpp";
}
#define OEDO_EACH_LIBRARY(Suite)                                                                           \
  class Suite : public EachLibrary {};                                                                     \
  INSTANTIATE_TEST_SUITE_P(, Suite,                                                                        \
                           ::testing::Values(LbfgsLibrary::lbfgspp, LbfgsLibrary::nlopt, LbfgsLibrary::oedo), \
                           library_name)
OEDO_EACH_LIBRARY(LbfgsConverges);
OEDO_EACH_LIBRARY(LbfgsPreconditioned);
OEDO_EACH_LIBRARY(LbfgsLimits);
OEDO_EACH_LIBRARY(LbfgsPath);
OEDO_EACH_LIBRARY(LbfgsHardLimit);

TEST_P(LbfgsConverges, PistonRandomClusters) {
  const Model m = model_for(LoadingModel::piston);
  for (double p : {0.1, 3.0})
    for (std::uint64_t seed : {1u, 2u, 3u, 4u, 5u})
      expect_converges(testing::random_cluster(seed, m), m, p * m.P_o,
                       "piston P/P_o " + std::to_string(p) + " seed " + std::to_string(seed), options());
}

TEST_P(LbfgsConverges, SlabRandomClusters) {
  const Model m = model_for(LoadingModel::slab);
  int tested = 0;
  for (std::uint64_t seed = 1; seed < 60 && tested < 4; ++seed) {
    const State s = testing::random_cluster(seed, m);
    if (!bonded_network(s)) continue;
    ++tested;
    for (double p : {0.1, 3.0})
      expect_converges(s, m, p * m.P_o, "slab P/P_o " + std::to_string(p) + " seed " + std::to_string(seed),
                       options());
  }
  EXPECT_EQ(tested, 4);
}

// A bulk box with its strain free jams against the periodic images; it must stay above what
// the model represents: L > 4a for the core's neighbour search, and more than twice the
// separation of any bonded pair (1.25 to 1.5 at rest), or the minimum image of a bond jumps. Hence
// frictionless spheres for the free box (16 jam near L = 2.4) and bonds only in a fixed box.
TEST_P(LbfgsConverges, BulkIsoFrictionlessRandomClusters) {
  Model m = model_for(LoadingModel::bulk, BoxMode::iso);
  m.bond_mode = BondMode::none;
  for (std::uint64_t seed : {1u, 2u, 3u, 4u}) {
    State s = testing::random_cluster(seed, m, 16);
    s.bonds = BondList(s.size(), s.pins_per_sphere);
    expect_converges(s, m, 0.1 * m.P_o, "bulk iso seed " + std::to_string(seed), options());
  }
}

TEST_P(LbfgsConverges, BulkFixedBoxBondedRandomClusters) {
  const Model m = model_for(LoadingModel::bulk, BoxMode::fixed);
  for (std::uint64_t seed : {1u, 2u, 3u, 4u})
    expect_converges(testing::random_cluster(seed, m), m, m.P_o, "bulk fixed seed " + std::to_string(seed),
                     options());
}

// The Hessian preconditioner (LbfgsOptions::precondition_every) on the same clusters: the same
// convergence guarantees, with the preconditioner factorized and, every few iterations, refreshed.
TEST_P(LbfgsPreconditioned, ConvergesOnEveryLoadingModel) {
  LbfgsOptions options = this->options();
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

TEST_P(LbfgsLimits, TinyBudgetReportsMaxIterations) {
  const Model m = model_for(LoadingModel::piston);
  State s = testing::random_cluster(1, m);
  LbfgsOptions options = this->options();
  options.max_evaluations = 15;
  const MinimizeSummary r = minimize_lbfgs(s, DofMap::build(s, m), Enthalpy(m, m.P_o), options);
  EXPECT_EQ(r.termination, Termination::max_iterations) << r.message;
  EXPECT_GT(r.residual.relative, options.tolerance);
  EXPECT_NE(r.message.find("budget"), std::string::npos) << r.message;
  expect_feasible(s, m);
}

// The budget is a bound, not a hint: NLopt's L-BFGS can call the objective once more than its
// maxeval (the LBFGS approach's test spent 196 of 195 on one path), so the run enforces it.
// Every budget from 2 to 120 on three clusters: at most the budget plus the one evaluation of the
// returned state.
TEST_P(LbfgsLimits, NoBudgetIsOverspent) {
  const Model m = model_for(LoadingModel::piston);
  int capped = 0;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const State start = testing::random_cluster(seed, m);
    const DofMap dofs = DofMap::build(start, m);
    for (int budget = 2; budget <= 120; ++budget) {
      State s = start;
      LbfgsOptions options = this->options();
      options.max_evaluations = budget;
      const MinimizeSummary r = minimize_lbfgs(s, dofs, Enthalpy(m, 3.0 * m.P_o), options);
      ASSERT_LE(r.evaluations, budget + 1) << "seed " << seed << ": " << r.message;
      capped += r.termination == Termination::max_iterations;
    }
  }
  EXPECT_GT(capped, 100);  // most budgets do bind: the bound is exercised
}

// Asked for a relative residual of 1e-15, below what double precision lets these clusters reach
// (1e-15 to 2e-14, by the energy or by gradient differences), each library must stop in bounded
// time, say stalled, name itself, and keep the best state it reached. LBFGSpp, before
// LbfgsRun::kStaleEvaluations, spent the whole budget of 200000 evaluations on the first cluster,
// its Armijo test passing at an unchanged energy.
TEST_P(LbfgsLimits, RoundOffStallIsReportedNotConverged) {
  const Model m = model_for(LoadingModel::piston);
  for (bool differences : {false, true})
    for (std::uint64_t seed : {1u, 2u}) {
      const std::string what = "seed " + std::to_string(seed) + (differences ? ", gradient differences" : "");
      State s = testing::random_cluster(seed, m);
      const double start = residual_of(s, m, m.P_o).relative;
      LbfgsOptions options = this->options();
      options.tolerance = 1e-15;
      options.gradient_differences = differences;
      const MinimizeSummary r = minimize_lbfgs(s, DofMap::build(s, m), Enthalpy(m, m.P_o), options);
      EXPECT_EQ(r.termination, Termination::stalled) << what << ": " << r.message;
      EXPECT_LT(r.evaluations, 10000) << what << ": " << r.message;
      EXPECT_GT(r.residual.relative, options.tolerance) << what;
      EXPECT_LT(r.residual.relative, 1e-3 * start) << what;
      EXPECT_NE(r.message.find(std::string(lbfgs_library_name(GetParam())) + " run"), std::string::npos)
          << r.message;
      EXPECT_DOUBLE_EQ(residual_of(s, m, m.P_o).relative, r.residual.relative) << what;
    }
}

// The tolerance must not choose the path (LbfgsObjective's kappa, a power of two): from one start a
// tighter tolerance goes further along the looser one's path, so the residuals of the states that
// lowered the enthalpy, in order, are the looser run's followed by more, bit for bit. With kappa =
// 1e-7 / tolerance (before session 21) the test fails for both libraries: the sequences part.
TEST_P(LbfgsPath, ATighterToleranceContinuesTheSamePath) {
  const Model m = model_for(LoadingModel::piston);
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const State start = testing::random_cluster(seed, m);
    const DofMap dofs = DofMap::build(start, m);
    const Enthalpy enthalpy(m, 3.0 * m.P_o);
    struct Path {
      std::vector<double> residuals;
      int evaluations = 0;
    };
    auto lowerings = [&](double tolerance) {
      Path path;
      std::vector<double>& residuals = path.residuals;
      LbfgsOptions o = options();
      o.tolerance = tolerance;
      o.on_lower = [&](double r) { residuals.push_back(r); };
      State s = start;
      const MinimizeSummary r = minimize_lbfgs(s, dofs, enthalpy, o);
      EXPECT_EQ(r.termination, Termination::converged) << "seed " << seed << ": " << r.message;
      path.evaluations = r.evaluations;
      return path;
    };
    const Path a = lowerings(1e-9), b = lowerings(1e-11);
    const std::vector<double>&loose = a.residuals, &tight = b.residuals;
    ASSERT_GT(loose.size(), 10u) << "seed " << seed;
    // The tighter stop can come at a trial that did not lower the enthalpy (LBFGSpp, seed 2).
    ASSERT_GE(tight.size(), loose.size()) << "seed " << seed;
    EXPECT_GT(b.evaluations, a.evaluations) << "seed " << seed;
    std::size_t same = 0;
    while (same < loose.size() && tight[same] == loose[same]) ++same;
    EXPECT_EQ(same, loose.size()) << "seed " << seed << ": the paths part at lowering " << same << " of "
                                  << loose.size();
  }
}

// Frictionless soft spheres at uniform random positions in a fixed periodic box, as in the peer
// benchmark (bench/peer): above jamming (phi 0.7) L-BFGS converges linearly, over many iterations,
// to a state whose largest residual force is several times its rms.
State jammed_bulk(std::uint64_t seed, int n, double phi, const Model& m) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  State s;
  const double side = std::cbrt(n * (4.0 / 3.0) * M_PI * m.a * m.a * m.a / phi);
  s.box.length = Eigen::Vector3d::Constant(side);
  s.box.periodic_z = true;
  for (int i = 0; i < n; ++i) {
    s.position.push_back(side * Eigen::Vector3d(uni(rng), uni(rng), uni(rng)));
    s.orientation.push_back(Eigen::Quaterniond::Identity());
    s.aggregate.push_back(0);
  }
  s.pins_per_sphere = 0;
  s.set_pins({});
  s.bonds = BondList(n, 0);
  return s;
}

// solver.residual_norm = rms: the stop reads the spheres' root mean square, which the largest
// sphere's residual bounds from above, so the same path stops sooner, at a state whose rms (measured
// afresh) meets the tolerance and whose largest residual does not yet. If the option were not
// wired through, both runs would take the same evaluations and the largest residual would be met.
TEST_P(LbfgsPath, AnRmsStopEndsTheSamePathSooner) {
  Scene scene;
  scene.loading.model = LoadingModel::bulk;
  scene.loading.box = BoxMode::fixed;
  scene.bonds.mode = BondMode::none;
  scene.system.pins_per_sphere = 0;
  scene.core.hard_limit = false;
  scene.core.stiffness = 1.0;
  const Model m = Model::from_scene(scene);
  const double pressure = 2.0 * m.P_o, tolerance = 1e-9;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const State start = jammed_bulk(seed, 64, 0.7, m);
    const DofMap dofs = DofMap::build(start, m);
    const Enthalpy enthalpy(m, pressure);
    auto run = [&](ResidualNorm norm, State& s) {
      LbfgsOptions o = options();
      o.tolerance = tolerance;
      o.norm = norm;
      s = start;
      const MinimizeSummary r = minimize_lbfgs(s, dofs, enthalpy, o);
      EXPECT_EQ(r.termination, Termination::converged) << "seed " << seed << ": " << r.message;
      return r;
    };
    State by_max, by_rms;
    const MinimizeSummary a = run(ResidualNorm::max, by_max), b = run(ResidualNorm::rms, by_rms);
    const Residual at_rms = residual_of(by_rms, m, pressure);
    EXPECT_LE(at_rms.relative_rms, tolerance) << "seed " << seed;
    EXPECT_EQ(at_rms.relative_rms, b.residual.relative_rms) << "seed " << seed;
    EXPECT_GT(at_rms.relative, tolerance) << "seed " << seed;
    EXPECT_LT(b.evaluations, a.evaluations) << "seed " << seed;
    EXPECT_NE(b.message.find("rms relative residual"), std::string::npos) << b.message;
    RecordProperty("evaluations_max_rms_seed" + std::to_string(seed),
                   std::to_string(a.evaluations) + " " + std::to_string(b.evaluations));
  }
}

// Overlaps drawn just below the hard limit under a pressure that pushes them into it: line-search
// trials past the limit happen and must be backed off, and the result stays feasible.
TEST_P(LbfgsHardLimit, StartNearTheLimitNeverReturnsInfeasible) {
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
    const MinimizeSummary r = minimize_lbfgs(s, DofMap::build(s, m), Enthalpy(m, pressure), options(), &stats);
    refused += stats.infeasible_trials;
    EXPECT_EQ(r.termination, Termination::converged) << "seed " << seed << ": " << r.message;
    expect_feasible(s, m);
    EXPECT_LE(residual_of(s, m, pressure).relative, 1e-10);
  }
  EXPECT_GT(refused, 0) << "no trial crossed the limit: the back-off was not exercised";
}

TEST_P(LbfgsHardLimit, InfeasibleStartFailsAndLeavesTheState) {
  const Model m = model_for(LoadingModel::piston);
  State s = testing::random_cluster(1, m);
  // Push sphere 1 into its parent past delta_max.
  const Eigen::Vector3d d = s.box.minimum_image(s.position[1] - s.position[0]);
  s.position[1] = s.position[0] + d.normalized() * (2 * m.a - 1.2 * m.delta_max);
  const State before = s;
  const MinimizeSummary r = minimize_lbfgs(s, DofMap::build(s, m), Enthalpy(m, m.P_o), options());
  EXPECT_EQ(r.termination, Termination::failure);
  EXPECT_NE(r.message.find("infeasible"), std::string::npos) << r.message;
  EXPECT_EQ(s.position, before.position);
}

TEST_P(LbfgsHardLimit, AStartAHairFromTheLimitRescalesOrStopsWhereTheCallerAsks) {
  const Model m = model_for(LoadingModel::piston);
  State s = testing::random_cluster(1, m);
  // Sphere 1 pressed into its parent to 1e-9 of the hard limit: the barrier's curvature there is
  // k_c s0^2 / s^2 ~ 1e15 k_c.
  const Eigen::Vector3d d = s.box.minimum_image(s.position[1] - s.position[0]);
  s.position[1] = s.position[0] + d.normalized() * (2 * m.a - m.delta_max + 1e-9);
  expect_feasible(s, m);
  const State before = s;
  LbfgsOptions o = options();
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
  const MinimizeSummary all = minimize_lbfgs(t, dofs, Enthalpy(m, m.P_o), options(), &stats);
  EXPECT_EQ(all.termination, Termination::converged) << all.message;
  EXPECT_GT(stats.rescales, 0);
  EXPECT_LT(all.evaluations, 20000) << all.message;
  std::printf("[ lbfgs ] pair 1e-9 from the limit: %d evaluations, %d rescales\n", all.evaluations, stats.rescales);
  o.max_barrier_stiffening = 0.5;
  std::string why;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("max_barrier_stiffening = 0.5"), std::string::npos) << why;
}

// The rms against sums written out by hand, over spheres with and without rotations, a wall
// and the box: Residual::relative_rms and the per-evaluation relative_residual must be the same
// number, bit for bit, since the stop rule reads one and the report the other.
TEST(ResidualNorms, RmsIsTheRootMeanSquareOverSpheres) {
  DofMap dofs;
  dofs.translation = {0, 3, 6};
  dofs.rotation = {9, -1, 12};
  dofs.wall_bottom = 15;
  dofs.wall_top = 16;
  dofs.size = 17;
  Eigen::VectorXd g(17);
  g << 3, 4, 0, /**/ 0, 0, 1, /**/ 2, 0, 0, /**/ 0, 6, 8, /**/ 1, 0, 0, /**/ -0.5, 0.25;
  const ResidualScales scales{2.0, 4.0, 1.0, 0.5};
  const Residual r = measure_residual(g, dofs, scales);
  const double force_rms = std::sqrt((25.0 + 1.0 + 4.0) / 3.0), torque_rms = std::sqrt((100.0 + 1.0) / 2.0);
  EXPECT_DOUBLE_EQ(r.relative_rms, std::max({force_rms / 2.0, torque_rms / (0.5 * 2.0), 0.5 / 4.0}));
  EXPECT_DOUBLE_EQ(r.relative, std::max({5.0 / 2.0, 10.0 / (0.5 * 2.0), 0.5 / 4.0}));
  EXPECT_EQ(relative_residual(g, dofs, scales, ResidualNorm::rms), r.relative_rms);
  EXPECT_EQ(relative_residual(g, dofs, scales, ResidualNorm::max), r.relative);
  EXPECT_EQ(relative_residual(r, ResidualNorm::rms), r.relative_rms);
  EXPECT_EQ(relative_residual(r, ResidualNorm::max), r.relative);
  // A wall imbalance counts by its own size under either norm.
  g[16] = 40.0;
  EXPECT_DOUBLE_EQ(relative_residual(g, dofs, scales, ResidualNorm::rms), 10.0);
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
