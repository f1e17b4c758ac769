// Newton on a frictionless gas compacted to jamming in one minimization (60 spheres, phi 0.3, piston,
// P/P_o = 0.1): the number of accepted steps is set by the contacts that open and close on the way,
// not by the trust region (measured 470 to 570 for max_step 0.02 to 1). It used to be reported as a
// failure (relative residual 8) only because the driver's default cap is 500 steps.
#include <gtest/gtest.h>

#include "oedo/build/initial_state.hpp"
#include "oedo/scene/scene_io.hpp"
#include "oedo/solve/newton.hpp"

namespace oedo {
namespace {

TEST(NewtonPacking, GasCompactedToJammingConvergesAndIsCertified) {
  const Scene scene = load_scene(std::nullopt, {"initial.kind=random", "system.N=60", "initial.phi=0.3",
                                                "bonds.mode=none", "box.Lx=4", "box.Ly=4"});
  const Model model = Model::from_scene(scene);
  State s = build_initial_state(scene, model);
  const DofMap dofs = DofMap::build(s, model);
  const Enthalpy enthalpy(model, 0.1 * model.P_o);
  NewtonOptions o;
  o.max_iterations = 2000;
  NewtonStatistics stats;
  const MinimizeSummary m = minimize_newton(s, dofs, enthalpy, o, &stats);
  EXPECT_EQ(m.termination, Termination::converged) << m.message;
  EXPECT_TRUE(m.certified) << m.message;
  EXPECT_LE(m.residual.relative, o.tolerance);
  // Hundreds of steps (533 measured): fewer and the test would no longer cover the long path.
  EXPECT_GT(m.iterations, 300) << m.message;
  EXPECT_EQ(m.negative_modes, 0);
}

}  // namespace
}  // namespace oedo
