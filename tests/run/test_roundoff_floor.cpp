// At small loads the requested relative tolerance (of pi a^2 P) asks for forces below what double
// precision resolves. Newton then stops at the round-off floor and must call that converged only
// when every residual is within the floor, saying so; a stall far above the floor stays a stall.
// Below the enthalpy's round-off Newton judges steps by the residual, and a damped step that moves
// the residual by less than its rounding must not shrink the trust region to nothing.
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

// The N = 512 sediment at P/P_o = 6310 stalled at 25.8 times its floor: its residual lay along a
// mode soft against the initial shift's damping, the damped step (3.5e-8 long) left it where it was,
// below what the enthalpy resolves, and the radius shrank to a quarter of that step, again and
// again (bench/README.md). A shift of 1e10 stands in for that mode here: an equilibrium of 64
// spheres at P/P_o = 100 with its stiffest sphere moved 1e-10 sideways, whose damped step changes
// nothing. Without the undamped retry the solve stalls far above the floor (1720 times); with it,
// one Newton step converges.
TEST(UnresolvedSteps, ADampedStepTheEnthalpyCannotJudgeIsRetriedUndampedBeforeTheRadiusShrinks) {
  Problem pr = problem(kSmallSediment, 100.0);
  ASSERT_EQ(minimize_newton(pr.state, pr.dofs, pr.enthalpy, options(NewtonOptions{}.floor_factor)).termination,
            Termination::converged);
  const Evaluation ev = pr.enthalpy.evaluate(pr.state, pr.dofs, Need::hessian);
  Eigen::VectorXd diagonal = Eigen::VectorXd::Zero(pr.dofs.size);
  for (const auto& t : ev.triplets)
    if (t.row() == t.col()) diagonal[t.row()] += t.value();
  int stiffest = 0;
  for (int i = 0; i < pr.state.size(); ++i)
    if (diagonal[pr.dofs.translation[i]] > diagonal[pr.dofs.translation[stiffest]]) stiffest = i;
  pr.state.position[stiffest].x() += 1e-10;

  for (bool retry : {false, true}) {
    State state = pr.state;
    NewtonOptions o = options(NewtonOptions{}.floor_factor);
    o.initial_shift = 1e10;
    o.undamped_retry = retry;
    NewtonStatistics statistics;
    const MinimizeSummary r = minimize_newton(state, pr.dofs, pr.enthalpy, o, &statistics);
    SCOPED_TRACE(retry ? "with the undamped retry" : "without it");
    if (!retry) {
      EXPECT_EQ(r.termination, Termination::stalled) << r.message;
      EXPECT_GT(r.residual.floor_ratio, 100.0) << r.message;
    } else {
      ASSERT_EQ(r.termination, Termination::converged) << r.message;
      EXPECT_LE(r.residual.relative, o.tolerance) << r.message;
      EXPECT_GE(statistics.undamped_retries, 1);
      EXPECT_LE(r.iterations, 3) << r.message;
      EXPECT_TRUE(r.certified) << r.message;
    }
  }
}

}  // namespace
}  // namespace oedo
