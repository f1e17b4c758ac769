// At small loads the requested relative tolerance (of pi a^2 P) asks for forces below what double
// precision resolves. Newton then stops at the round-off floor and must call that converged only
// when every residual is within the floor, saying so; a stall far above the floor stays a stall.
#include <gtest/gtest.h>

#include "oedo/build/initial_state.hpp"
#include "oedo/scene/scene_io.hpp"
#include "oedo/solve/newton.hpp"

namespace oedo {
namespace {

struct Problem {
  Model model;
  State state;
  DofMap dofs;
  Enthalpy enthalpy;
};

Problem problem(const std::vector<std::string>& overrides, double p) {
  const Scene scene = load_scene(std::nullopt, overrides);
  Model model = Model::from_scene(scene);
  State state = build_initial_state(scene, model);
  DofMap dofs = DofMap::build(state, model);
  return {model, state, dofs, Enthalpy(model, p * model.P_o)};
}

const std::vector<std::string> kSmallSediment = {"system.N=64", "box.Lx=6", "box.Ly=6"};

NewtonOptions options(double floor_factor) {
  NewtonOptions o;
  o.max_iterations = 20000;
  o.floor_factor = floor_factor;
  return o;
}

// Measured: relative residual 1.8e-8 against a floor of 7.5e-7 (|F|max = 9e-14 k 2a, while
// pi a^2 P = 5e-6 k 2a).
TEST(RoundoffFloor, TinyLoadEndsConvergedAtTheFloorAndSaysSo) {
  Problem pr = problem(kSmallSediment, 1e-5);
  const NewtonOptions o = options(NewtonOptions{}.floor_factor);
  const MinimizeSummary r = minimize_newton(pr.state, pr.dofs, pr.enthalpy, o);
  ASSERT_EQ(r.termination, Termination::converged) << r.message;
  EXPECT_GT(r.residual.relative, o.tolerance) << "the tolerance was reachable: the test says nothing";
  EXPECT_LE(r.residual.relative, r.residual.floor);
  EXPECT_GT(r.residual.floor_ratio, 0.0);
  EXPECT_LE(r.residual.floor_ratio, 1.0);
  EXPECT_NE(r.message.find("round-off floor"), std::string::npos) << r.message;
  EXPECT_TRUE(r.certified) << r.message;
}

TEST(RoundoffFloor, WithoutTheFloorTheSameSolveStalls) {
  Problem pr = problem(kSmallSediment, 1e-5);
  NewtonOptions o = options(0.0);
  o.noise_shifts = 0;
  const MinimizeSummary r = minimize_newton(pr.state, pr.dofs, pr.enthalpy, o);
  EXPECT_EQ(r.termination, Termination::stalled) << r.message;
  EXPECT_FALSE(r.certified);
}

// An estimate that is short (factor 4 instead of 32, as the default is short on some dofs of the
// E_d/E_o = 1e4 sediments): the same solve stalls at 1.36 times that floor, the residual that
// rounding holds the largest, unless Newton measures the rounding at the stall, takes it into the
// floor and ends converged there, saying so. (Factor 1 stalls at 1.04 times the floor either way:
// below that the positions' own quantization, which the estimate stands for and shifts do not
// sample, holds the residual.)
TEST(RoundoffFloor, TheRoundingMeasuredAtAStallFillsInWhereTheEstimateIsShort) {
  for (int shifts : {0, 8}) {
    Problem pr = problem(kSmallSediment, 1e-5);
    NewtonOptions o = options(4.0);
    o.noise_shifts = shifts;
    const MinimizeSummary r = minimize_newton(pr.state, pr.dofs, pr.enthalpy, o);
    SCOPED_TRACE(shifts ? "rounding measured" : "estimate alone");
    EXPECT_GT(r.residual.relative, o.tolerance) << "the tolerance was reachable: the test says nothing";
    if (shifts == 0) {
      EXPECT_EQ(r.termination, Termination::stalled) << r.message;
      EXPECT_GT(r.residual.floor_ratio, 1.0) << r.message;
    } else {
      ASSERT_EQ(r.termination, Termination::converged) << r.message;
      EXPECT_LE(r.residual.floor_ratio, 1.0);
      EXPECT_NE(r.message.find("measured by rigid shifts"), std::string::npos) << r.message;
      EXPECT_TRUE(r.certified) << r.message;
    }
  }
}

// The fresh column at P/P_o = 1e-10 stalls with a relative residual of 1: a soft tilt mode that the
// load barely drives, with contacts the permanent bonds hold in the barrier. Not converged: some
// dof's residual is 1e10 times its floor. (The largest floor over all dofs depends on where the
// stall lands: 0.079 of pi a^2 P without the barrier duals, after 542 iterations, and 1.03 with
// them, after 71; so the per-dof ratio, the criterion Newton applies, is what is checked.)
TEST(RoundoffFloor, AStallFarAboveTheFloorStaysAStall) {
  for (bool duals : {false, true}) {
    Problem pr = problem({"initial.kind=column", "initial.column_layers=6", "bonds.mode=permanent", "box.Lx=3.5",
                          "box.Ly=3.5"},
                         1e-10);
    NewtonOptions o = options(NewtonOptions{}.floor_factor);
    o.barrier_duals = duals;
    ASSERT_GT(o.noise_shifts, 0) << "the measured rounding must not turn this stall into convergence";
    const MinimizeSummary r = minimize_newton(pr.state, pr.dofs, pr.enthalpy, o);
    SCOPED_TRACE(duals ? "with barrier duals" : "without barrier duals");
    EXPECT_EQ(r.termination, Termination::stalled) << r.message;
    EXPECT_GT(r.residual.floor_ratio, 10.0) << r.message;
    EXPECT_FALSE(r.certified) << r.message;
  }
}

}  // namespace
}  // namespace oedo
