// oedo's own L-BFGS driver (src/solve/lbfgs_fused.cpp) claims LBFGSpp's algorithm: from the same
// start and budget it must take the same line-search decisions (evaluation and iteration counts)
// to the same points, up to rounding, with rotations, walls and a ring of pairs that wraps.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "oedo/solve/lbfgs.hpp"
#include "solve/lbfgs_run.hpp"
#include "support/random_cluster.hpp"

namespace oedo {
namespace {

Model model_for(LoadingModel loading) {
  Scene scene;
  scene.loading.model = loading;
  scene.loading.box = BoxMode::fixed;
  return Model::from_scene(scene);
}

struct Stopped {
  State state;
  MinimizeSummary summary;
};

Stopped minimize_for(State s, const Model& m, LbfgsLibrary library, int memory, int evaluations) {
  LbfgsOptions options;
  options.library = library;
  options.memory = memory;
  options.max_evaluations = evaluations;
  options.tolerance = 1e-15;  // the budget ends both runs, mid-path
  const DofMap dofs = DofMap::build(s, m);
  const MinimizeSummary r = minimize_lbfgs(s, dofs, Enthalpy(m, m.P_o), options);
  return {s, r};
}

double largest_difference(const State& a, const State& b) {
  double d = 0.0;
  for (int i = 0; i < a.size(); ++i) {
    d = std::max(d, (a.position[i] - b.position[i]).cwiseAbs().maxCoeff());
    if (!a.orientation.empty()) d = std::max(d, a.orientation[i].angularDistance(b.orientation[i]));
  }
  if (a.has_walls) d = std::max({d, std::abs(a.walls.top - b.walls.top), std::abs(a.walls.bottom - b.walls.bottom)});
  return d;
}

// The two differ in rounding alone (LBFGSpp runs in u / |g(0)|, divides by theta where oedo multiplies
// by its inverse, sums dot products in another order and takes some of them as differences), and on
// these clusters such differences grow fast: the largest over the twelve cases, relative to how far
// the runs went, is 1e-14 after 10 evaluations, 7e-12 after 20, 3e-11 after 30, 2e-8 after 40
// (measured with the committed driver). So the runs are compared after 20.
constexpr int kEvaluations = 20;

TEST(OedoLbfgs, TakesLbfgsppsStepsToTheSamePointsUpToRounding) {
  int compared = 0;
  for (LoadingModel loading : {LoadingModel::piston, LoadingModel::bulk})
    for (int memory : {2, 5})
      for (std::uint64_t seed : {1u, 2u, 3u}) {
        const Model m = model_for(loading);
        const State start = testing::random_cluster(seed, m, 8);
        const std::string what = std::string(loading == LoadingModel::piston ? "piston" : "bulk") + " memory " +
                                 std::to_string(memory) + " seed " + std::to_string(seed);
        const Stopped ours = minimize_for(start, m, LbfgsLibrary::oedo, memory, kEvaluations);
        const Stopped theirs = minimize_for(start, m, LbfgsLibrary::lbfgspp, memory, kEvaluations);
        ASSERT_EQ(ours.summary.termination, Termination::max_iterations) << what << ": " << ours.summary.message;
        ASSERT_EQ(theirs.summary.termination, Termination::max_iterations) << what << ": " << theirs.summary.message;
        EXPECT_EQ(ours.summary.evaluations, theirs.summary.evaluations) << what;
        EXPECT_EQ(ours.summary.iterations, theirs.summary.iterations) << what;
        // A wrong recursion moves the spheres by a sizeable part of how far both runs went.
        const double moved = largest_difference(theirs.state, start);
        EXPECT_GT(moved, 1e-2) << what;
        EXPECT_LT(largest_difference(ours.state, theirs.state), 1e-9 * moved) << what;
        EXPECT_NEAR(ours.summary.enthalpy, theirs.summary.enthalpy, 1e-12 * std::abs(theirs.summary.enthalpy))
            << what;
        ++compared;
      }
  EXPECT_EQ(compared, 12);
}

// The Wolfe conditions make s'y > 0 in exact arithmetic, but not in floating point: a step below
// half an ulp of x leaves x + step d == x, so s = 0 although the trial passed both tests. The driver
// must then end the run (minimize_lbfgs restarts from the lowest point) instead of dividing by s'y.
// A scripted one-dimensional objective walks it there in three evaluations: from 0 with slope -1e16
// to x = 1e16 (one pair, s = y, so the next direction is 1), whose trial 1e16 + 1 rounds to 1e16.
TEST(OedoLbfgs, EndsTheRunOnACorrectionPairWithoutCurvature) {
  struct Scripted {
    double x, f, g;
  };
  const std::vector<Scripted> script = {{0.0, 0.0, -1e16}, {1e16, -1e30, -1.0}, {1e16, -2e30, 0.0}};
  std::size_t calls = 0;
  bool off_script = false;
  const detail::FusedObjective objective{[&](const Eigen::VectorXd& x, Eigen::VectorXd& g) {
                                           if (calls >= script.size() || x[0] != script[calls].x) {
                                             off_script = true;
                                             g.setZero();
                                             return 0.0;  // no lower than the start: the run must end
                                           }
                                           g[0] = script[calls].g;
                                           return script[calls++].f;
                                         },
                                         [&] { return off_script; }};
  const detail::LbfgsRunEnd end = detail::run_fused(objective, 1, 5);
  EXPECT_FALSE(off_script) << "evaluated off the script after " << calls << " evaluations";
  EXPECT_EQ(calls, script.size());
  EXPECT_EQ(end.code, "a correction pair with s'y <= 0");
  EXPECT_FALSE(end.fatal);
}

// Near the hard limit the steps a line search may accept can lie in a narrow window: too short
// below it (the curvature condition fails, the step grows by 2.1), too long above (no sufficient
// decrease, it shrinks by 0.5). Each grow-and-shrink moves the step by 1.05x, so LBFGSpp's 20 trials
// can straddle a window of 1.7 % forever. The driver must then bisect the bracket. A one-dimensional
// objective from 0 with slope -1: f = -x (too short: g = -1 < 0.9 g(0)) up to 6, f = -6 - (x - 6) / 2
// in [6, 6.1] (both conditions), f = 1 beyond (too long). The backtracking's trials alone are 1, 2.1,
// 4.41, 9.26, 4.63, ... 5.91, 12.4, 6.205, 3.10, 6.52, 3.26: none inside.
TEST(OedoLbfgs, BisectsABracketTheBacktrackingStraddles) {
  int calls = 0;
  double lowest = 0.0;
  const detail::FusedObjective objective{[&](const Eigen::VectorXd& x, Eigen::VectorXd& g) {
                                           ++calls;
                                           const double t = x[0];
                                           double f = 1.0;
                                           g[0] = 0.0;
                                           if (t <= 6.0) {
                                             f = -t;
                                             g[0] = -1.0;
                                           } else if (t <= 6.1) {
                                             f = -6.0 - 0.5 * (t - 6.0);
                                             g[0] = -0.5;
                                           }
                                           lowest = std::min(lowest, f);
                                           return f;
                                         },
                                         [&] { return calls > 200; }};
  detail::run_fused(objective, 1, 5);
  EXPECT_LT(lowest, -6.0) << "no trial inside the window in " << calls << " evaluations";
}

}  // namespace
}  // namespace oedo
