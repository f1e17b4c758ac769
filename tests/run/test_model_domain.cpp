// States outside the model's domain must be reported, not returned as equilibria: a bulk box
// compressed towards the shortest length the model is defined for (twice the reach of its neighbour
// searches) stops there, with every solver, and the step says the box is held by that limit instead
// of claiming an equilibrium or crashing in a neighbour search; pistons that cross (a soft core
// without the hard limit under a large load) are reported as such.
#include <gtest/gtest.h>

#include "oedo/build/initial_state.hpp"
#include "oedo/run/equilibrate.hpp"
#include "oedo/scene/scene_io.hpp"

namespace oedo {
namespace {

void expect_held_by_the_limit(const std::vector<std::string>& overrides, SolverKind kind, double p) {
  Scene scene = load_scene(std::nullopt, overrides);
  scene.solver.kind = kind;
  const Model model = Model::from_scene(scene);
  State s = build_initial_state(scene, model);
  StepReport r;
  ASSERT_NO_THROW(r = equilibrate(s, model, p, scene.solver));
  EXPECT_FALSE(r.settled);
  EXPECT_NE(r.message.find("domain limit"), std::string::npos) << r.message;
  EXPECT_TRUE(model.box_in_domain(s.box)) << "L_z = " << s.box.length.z();
}

// One frictionless sphere in a 3.2^3 box at P/P_o = 1: nothing resists, the box shrinks to L_z = 2.
TEST(BoxDomain, LoneSphereInABulkBoxStopsAtTheLimit) {
  const std::vector<std::string> scene = {"system.N=1", "initial.kind=random", "bonds.mode=none", "loading.model=bulk",
                                          "box.Lx=3.2", "box.Ly=3.2", "box.Lz=3.2"};
  for (SolverKind kind : {SolverKind::newton, SolverKind::lbfgs, SolverKind::explicit_stepper})
    expect_held_by_the_limit(scene, kind, 1.0);
}

// Bonded spheres in an iso box: the bond pass searches to 2a + l_a, so the limit is 2 (2a + l_a) = 3.
TEST(BoxDomain, BondedGasInAnIsoBoxStopsAtTheBondSearchLimit) {
  expect_held_by_the_limit({"system.N=16", "initial.kind=random", "loading.model=bulk", "loading.box=iso",
                            "initial.phi=0.1", "box.Lx=4", "box.Ly=4", "solver.max_iterations=300"},
                           SolverKind::newton, 0.01);
}

// At the limit every trial that shrinks the box further is infeasible. Newton used to accept a step
// halved 40-odd times to stay feasible, keep its trust radius, and repeat that at every iteration:
// on this scene (studies/extremes, bulk_bonded_iso) its fourth pass crept along the limit to the
// iteration cap, 20000 iterations of 49 trials each and 11 s, after a first pass of 383
// iterations. A step halved that far now sets the radius, which collapses: the passes stall after
// 92, 74, 27 and 2 iterations, at the same residuals, and the step reports the limit. (The cap is
// lowered to 2000 so that a creep fails fast.)
TEST(BoxDomain, NewtonDoesNotCreepAlongTheLimitToItsIterationCap) {
  Scene scene = load_scene(std::nullopt, {"system.N=32", "initial.kind=random", "loading.model=bulk", "loading.box=iso",
                                          "initial.phi=0.1", "box.Lx=4", "box.Ly=4", "solver.max_iterations=2000"});
  scene.solver.kind = SolverKind::newton;
  const Model model = Model::from_scene(scene);
  State s = build_initial_state(scene, model);
  std::vector<PassReport> passes;
  const StepReport r = equilibrate(s, model, 0.01, scene.solver, {}, [&](const PassReport& p) { passes.push_back(p); });
  EXPECT_NE(r.message.find("domain limit"), std::string::npos) << r.message;
  ASSERT_FALSE(passes.empty());
  for (const PassReport& p : passes) {
    EXPECT_NE(p.minimization.termination, Termination::max_iterations)
        << "pass " << p.pass << ": " << p.minimization.message;
    EXPECT_LT(p.minimization.iterations, 300) << "pass " << p.pass;
  }
}

// E_d/E_o = 1 gives k_c = 5 k; without the hard limit P/P_o = 100 squeezes the pistons past each
// other (measured: H = -18.9 with both Newton and the explicit stepper, phi reported 0).
TEST(PistonDomain, CrossedPistonsAreReportedNotSettled) {
  Scene scene = load_scene(std::nullopt, {"system.N=32", "initial.N_a=16", "system.n_t=100", "box.Lx=5", "box.Ly=5",
                                          "bonds.fragility=1", "core.hard_limit=false"});
  for (SolverKind kind : {SolverKind::newton, SolverKind::explicit_stepper}) {
    scene.solver.kind = kind;
    const Model model = Model::from_scene(scene);
    State s = build_initial_state(scene, model);
    StepReport r;
    for (double p : {0.1, 1.0, 10.0, 100.0}) r = equilibrate(s, model, p, scene.solver);
    ASSERT_LE(s.walls.top, s.walls.bottom) << "the scene no longer crosses the pistons: the test says nothing";
    EXPECT_FALSE(r.settled);
    EXPECT_NE(r.message.find("pistons crossed"), std::string::npos) << r.message;
  }
}

}  // namespace
}  // namespace oedo
