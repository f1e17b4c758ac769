// The core's hard limit under a high load: from overlaps near delta_max at P/P_o = 1e3, Newton
// must converge while every accepted state stays feasible (trial steps past the limit are halved,
// never taken), and end with every overlap below a/10.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "oedo/energy/enthalpy.hpp"
#include "oedo/solve/newton.hpp"

namespace oedo {
namespace {

/// A triangular monolayer of frictionless spheres filling the periodic cell between the piston
/// walls: neighbours overlap by 0.9 delta_max, both walls by 0.8 delta_max, positions jittered.
State pressed_monolayer(const Model& m, std::uint64_t seed) {
  const int nx = 3, ny = 4;
  const double d = 2.0 * m.a - 0.9 * m.delta_max, row = d * std::sqrt(3.0) / 2.0;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.04 * m.delta_max, 0.04 * m.delta_max);
  State s;
  s.box.length = Eigen::Vector3d(nx * d, ny * row, 0.0);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      s.position.emplace_back((i + 0.5 * (j % 2)) * d + jitter(rng), j * row + jitter(rng), 1.0 + jitter(rng));
  const int n = s.size();
  s.orientation.assign(n, Eigen::Quaterniond::Identity());
  s.aggregate.assign(n, 0);
  s.bonds = BondList(n, 0);
  s.has_walls = true;
  s.walls = {1.0 - m.a + 0.8 * m.delta_max, 1.0 + m.a - 0.8 * m.delta_max};
  return s;
}

TEST(NewtonHardLimit, HighPressureStartNearTheLimitStaysFeasible) {
  Scene scene;
  scene.bonds.mode = BondMode::none;
  scene.loading.model = LoadingModel::piston;
  const Model m = Model::from_scene(scene);
  const Enthalpy enthalpy(m, 1e3 * m.P_o);
  int infeasible_trials = 0;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    State s = pressed_monolayer(m, seed);
    const DofMap dofs = DofMap::build(s, m);
    const Evaluation start = enthalpy.evaluate(s, dofs, Need::value);
    ASSERT_TRUE(start.feasible);
    ASSERT_GT(start.max_overlap, 0.8 * m.delta_max);
    int accepted = 0, bad = 0;
    double worst = 0.0;
    NewtonOptions options;
    options.on_accept = [&](const State&, const Evaluation& ev) {
      ++accepted;
      if (!ev.feasible || !std::isfinite(ev.energy.total()) || ev.max_overlap >= m.delta_max) ++bad;
      worst = std::max(worst, ev.max_overlap);
    };
    NewtonStatistics stats;
    const MinimizeSummary r = minimize_newton(s, dofs, enthalpy, options, &stats);
    SCOPED_TRACE("seed " + std::to_string(seed));
    EXPECT_EQ(r.termination, Termination::converged) << r.message;
    EXPECT_LE(r.residual.relative, 1e-10) << r.message;
    EXPECT_TRUE(r.certified) << r.message;
    EXPECT_EQ(bad, 0);
    EXPECT_EQ(accepted, r.iterations);
    EXPECT_LT(worst, m.delta_max);
    const Evaluation end = enthalpy.evaluate(s, dofs, Need::value);
    EXPECT_TRUE(end.feasible);
    EXPECT_LT(end.max_overlap, m.a / 10.0);
    // Each wall carries P A over 12 contacts, far beyond the soft law: all sit in the barrier.
    EXPECT_EQ(end.wall_contacts, 2 * s.size());
    EXPECT_GT(end.max_overlap, m.delta_max - 1e-3);
    infeasible_trials += stats.infeasible_trials;
    std::printf("[ newton ] hard limit seed %d: max overlap %.7f (delta_max %.3f), %d iterations, %d infeasible "
                "trials halved, %d factorizations, %.2g s\n",
                static_cast<int>(seed), end.max_overlap, m.delta_max, r.iterations, stats.infeasible_trials,
                stats.factorizations, r.seconds);
  }
  // The starts are close enough to the limit that full Newton steps do cross it.
  EXPECT_GT(infeasible_trials, 0);
}

}  // namespace
}  // namespace oedo
