// Barrier duals (src/solve/barrier_duals.hpp): their curvature vanishes where the estimate equals
// the barrier force, their full step learns the load, and in Newton they reach the same minimum as
// without them in fewer iterations where loaded contacts must travel deep into the barrier.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "oedo/energy/enthalpy.hpp"
#include "oedo/solve/newton.hpp"
#include "solve/barrier_duals.hpp"
#include "support/small_sediment.hpp"

namespace oedo {
namespace {

BarrierContact wall_contact(double gap, double force, double curvature) {
  BarrierContact c;
  c.key = 7;
  c.gap = gap;
  c.overlap = 0.05 - gap;
  c.force = force;
  c.curvature = curvature;
  c.terms = 1;
  c.dof[0] = 0;
  c.weight[0] = 1.0;
  return c;
}

TEST(BarrierDuals, AddNothingUntilAStepTeachesThemTheLoad) {
  detail::BarrierDuals duals(1e10);
  const std::vector<BarrierContact> start{wall_contact(1e-3, 50.0, 5e4)};
  duals.reset(start);
  std::vector<Eigen::Triplet<double>> triplets;
  duals.add_correction(start, triplets);
  EXPECT_TRUE(triplets.empty()) << "lambda = force: the step's Hessian is the enthalpy's";

  // A Newton step that would close the gap by 2e-3 (twice what is left) from force 50 with
  // curvature 5e4: the linearized force there, 50 + 5e4 * 2e-3 = 150, becomes lambda.
  const Eigen::VectorXd full = Eigen::VectorXd::Constant(1, 2e-3);
  const std::vector<BarrierContact> now{wall_contact(5e-4, 100.0, 2e5)};
  duals.advance(full, now);
  duals.add_correction(now, triplets);
  ASSERT_EQ(triplets.size(), 1u);
  EXPECT_DOUBLE_EQ(triplets[0].value(), (150.0 - 100.0) / 5e-4);

  // lambda never falls below the present force: a curvature below the barrier's own.
  duals.advance(-full, {wall_contact(4e-4, 125.0, 3e5)});
  triplets.clear();
  duals.add_correction({wall_contact(4e-4, 125.0, 3e5)}, triplets);
  EXPECT_TRUE(triplets.empty());
}

/// One sphere between the pistons, pressed at P/P_o: its two wall contacts carry P A.
State sphere_between_pistons(const Model& m, double overlap) {
  State s;
  s.box.length = Eigen::Vector3d(3.0, 3.0, 0.0);
  s.position.emplace_back(1.5, 1.5, 1.0);
  s.orientation.assign(1, Eigen::Quaterniond::Identity());
  s.aggregate.assign(1, 0);
  s.bonds = BondList(1, 0);
  s.has_walls = true;
  s.walls = {1.0 - m.a + overlap, 1.0 + m.a - overlap};
  return s;
}

TEST(BarrierDuals, ASpherePressedIntoThePistonsReachesTheSameRestInFewerIterations) {
  Scene scene;
  scene.bonds.mode = BondMode::none;
  scene.loading.model = LoadingModel::piston;
  const Model m = Model::from_scene(scene);
  int with = 0, without = 0;
  for (double p : {1e2, 1e4, 1e6}) {
    for (double overlap : {0.0, 0.03}) {
      State rest[2];
      for (bool duals : {false, true}) {
        State s = sphere_between_pistons(m, overlap);
        NewtonOptions options;
        options.barrier_duals = duals;
        const MinimizeSummary r = minimize_newton(s, DofMap::build(s, m), Enthalpy(m, p * m.P_o), options);
        ASSERT_EQ(r.termination, Termination::converged) << r.message;
        (duals ? with : without) += r.iterations;
        rest[duals] = s;
      }
      SCOPED_TRACE(::testing::Message() << "P/P_o " << p << ", starting overlap " << overlap);
      EXPECT_NEAR(rest[1].walls.bottom, rest[0].walls.bottom, 1e-13);
      EXPECT_NEAR(rest[1].walls.top, rest[0].walls.top, 1e-13);
      EXPECT_LT(rest[0].walls.top - rest[0].walls.bottom, 2 * (m.a - m.barrier_onset)) << "pressed into the barrier";
    }
  }
  std::printf("[ newton ] sphere between pistons: %d iterations without barrier duals, %d with\n", without, with);
  EXPECT_LT(with, 0.75 * without);
}

TEST(BarrierDuals, ATenfoldLoadOnABondedSedimentReachesTheSameMinimum) {
  testing::SmallSediment sed = testing::small_sediment();
  const DofMap dofs = DofMap::build(sed.state, sed.model);
  State start = sed.state;
  for (double p : {1.0, 10.0}) {
    const MinimizeSummary r = minimize_newton(start, dofs, Enthalpy(sed.model, p * sed.model.P_o), {});
    ASSERT_EQ(r.termination, Termination::converged) << r.message;
  }
  const Enthalpy enthalpy(sed.model, 100.0 * sed.model.P_o);
  double enthalpy_at[2];
  int halved[2], iterations[2];
  for (bool duals : {false, true}) {
    State s = start;
    NewtonOptions options;
    options.barrier_duals = duals;
    NewtonStatistics stats;
    const MinimizeSummary r = minimize_newton(s, dofs, enthalpy, options, &stats);
    ASSERT_EQ(r.termination, Termination::converged) << r.message;
    EXPECT_TRUE(r.certified) << r.message;
    enthalpy_at[duals] = r.enthalpy;
    halved[duals] = stats.infeasible_trials;
    iterations[duals] = r.iterations;
  }
  std::printf("[ newton ] sediment 10 -> 100 P_o: %d / %d iterations, %d / %d trials past the limit halved "
              "(without / with barrier duals)\n",
              iterations[0], iterations[1], halved[0], halved[1]);
  EXPECT_NEAR(enthalpy_at[1], enthalpy_at[0], 1e-12 * std::abs(enthalpy_at[0]));
  EXPECT_LT(halved[1], halved[0]);
}

}  // namespace
}  // namespace oedo
