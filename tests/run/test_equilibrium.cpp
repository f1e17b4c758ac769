// Equilibrium at one pressure, end to end through the shared scene builders: the implicit solvers
// agree with each other on elastic bodies, reach 1e-9 relative residual at every step of a small
// breakable compaction, and handle zero modes (a free sphere, two bonded spheres, rattlers).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <regex>

#include "oedo/build/initial_state.hpp"
#include "oedo/energy/dof_map.hpp"
#include "oedo/energy/enthalpy.hpp"
#include "oedo/energy/terms.hpp"
#include "oedo/run/equilibrate.hpp"
#include "oedo/run/pressure_protocol.hpp"
#include "oedo/scene/scene_io.hpp"
#include "oedo/solve/lbfgs.hpp"
#include "oedo/solve/newton.hpp"
#include "support/random_cluster.hpp"

namespace oedo {
namespace {

Scene scene_with(const std::vector<std::string>& overrides) { return load_scene(std::nullopt, overrides); }

/// The small breakable sediment several tests share: 32 spheres from two aggregates of 16, 100 pins
/// each, a 5 x 5 box, E_d/E_o = 1; `extra` overrides follow.
Scene small_sediment(const std::vector<std::string>& extra) {
  std::vector<std::string> all = {"system.N=32", "initial.N_a=16", "system.n_t=100",
                                  "box.Lx=5",    "box.Ly=5",       "bonds.fragility=1"};
  all.insert(all.end(), extra.begin(), extra.end());
  return scene_with(all);
}

/// b moved rigidly onto a: translated (walls too) so the centroids coincide and turned about z by the
/// angle that best superposes the lateral positions (orientations turned with it). A lone body between
/// frictionless walls in a periodic box has four exact zero modes: the three translations and the
/// rigid rotation about the vertical axis (measured below: the Hessian at either solver's end point
/// has exactly four eigenvalues below 1e-13, the next is 0.54 k for the tetrahedron and 0.20 k for
/// the column). Which point of that orbit a solver ends at depends on its path: before this alignment
/// Newton and L-BFGS differed by 7e-4 (tetrahedron) and 4e-3 (column), after it by 2e-12 and 8e-12.
State aligned(const State& a, const State& b) {
  Eigen::Vector3d ca = Eigen::Vector3d::Zero(), cb = Eigen::Vector3d::Zero();
  for (int i = 0; i < a.size(); ++i) {
    ca += a.position[i];
    cb += b.position[i];
  }
  ca /= a.size();
  cb /= b.size();
  double sin_sum = 0.0, cos_sum = 0.0;
  for (int i = 0; i < a.size(); ++i) {
    const Eigen::Vector3d p = b.position[i] - cb, q = a.position[i] - ca;
    cos_sum += p.x() * q.x() + p.y() * q.y();
    sin_sum += p.x() * q.y() - p.y() * q.x();
  }
  const Eigen::AngleAxisd turn(std::atan2(sin_sum, cos_sum), Eigen::Vector3d::UnitZ());
  State out = b;
  for (int i = 0; i < b.size(); ++i) {
    out.position[i] = ca + turn * (b.position[i] - cb);
    out.orientation[i] = Eigen::Quaterniond(turn) * b.orientation[i];
  }
  out.walls.bottom += ca.z() - cb.z();
  out.walls.top += ca.z() - cb.z();
  return out;
}

/// b - a in the solvers' tangent dofs (positions, rotation vectors, wall heights).
Eigen::VectorXd tangent_difference(const State& a, const State& b, const DofMap& dofs) {
  Eigen::VectorXd v = Eigen::VectorXd::Zero(dofs.size);
  for (int i = 0; i < a.size(); ++i) {
    v.segment<3>(dofs.translation[i]) = b.position[i] - a.position[i];
    if (dofs.rotation[i] >= 0) {
      const Eigen::AngleAxisd r(b.orientation[i] * a.orientation[i].inverse());
      v.segment<3>(dofs.rotation[i]) = r.angle() * r.axis();
    }
  }
  if (dofs.wall_bottom >= 0) {
    v[dofs.wall_bottom] = b.walls.bottom - a.walls.bottom;
    v[dofs.wall_top] = b.walls.top - a.walls.top;
  }
  return v;
}

/// The Hessian at a reference equilibrium, split into its zero modes and the rest.
struct Spectrum {
  Eigen::MatrixXd zero_modes;  ///< orthonormal columns
  double lowest = 0.0;         ///< smallest eigenvalue above the zero modes
  double highest = 0.0;
  /// v with its zero-mode components removed: what the enthalpy (to second order) can see.
  Eigen::VectorXd visible(const Eigen::VectorXd& v) const { return v - zero_modes * (zero_modes.transpose() * v); }
};

Spectrum spectrum(const State& s, const DofMap& dofs, const Enthalpy& enthalpy, int zero_modes) {
  const Evaluation ev = enthalpy.evaluate(s, dofs, Need::hessian);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(Eigen::MatrixXd(ev.hessian(dofs.size)));
  Spectrum out;
  out.zero_modes = eig.eigenvectors().leftCols(zero_modes);
  out.lowest = eig.eigenvalues()[zero_modes];
  out.highest = eig.eigenvalues()[dofs.size - 1];
  return out;
}

double gradient_norm(const State& s, const DofMap& dofs, const Enthalpy& enthalpy) {
  return enthalpy.evaluate(s, dofs, Need::gradient).gradient.norm();
}

double energy_magnitude(const EnergyParts& e) {
  return std::abs(e.bonds) + std::abs(e.core) + std::abs(e.walls) + std::abs(e.load);
}

struct ElasticCase {
  std::string name;
  std::vector<std::string> overrides;
};
void PrintTo(const ElasticCase& c, std::ostream* os) { *os << c.name; }

class SolversAgree : public ::testing::TestWithParam<ElasticCase> {};

/// The fresh body relaxed at P/P_o = 0.05 by Newton alone. With the L-BFGS approach first, the
/// column's line searches ran past its buckling and it ended upright or fallen against its periodic
/// image depending on the rounding of the enthalpy: compensated energy sums flipped it (wall
/// contacts 8 -> 3, the turn about z no longer a zero mode). Newton alone ends upright with either
/// summation (6 wall contacts, four zero modes, next eigenvalue 0.054 k).
bool relax_fresh_body(State& body, const Model& model, Scene::Solver solver) {
  solver.kind = SolverKind::newton;
  solver.lbfgs_approach = 0.0;
  return equilibrate(body, model, 0.05, solver).settled;
}

/// Zero modes of a lone body between the pistons: 3 translations + the rotation about z (see aligned).
constexpr int kLoneBodyZeroModes = 4;

TEST_P(SolversAgree, NewtonAndLbfgsReachTheSameEquilibrium) {
  Scene scene = scene_with(GetParam().overrides);
  const Model model = Model::from_scene(scene);
  State start = build_initial_state(scene, model);
  // Relax the freshly bonded body first, then compare the response to a load increment from there.
  ASSERT_TRUE(relax_fresh_body(start, model, scene.solver));

  std::vector<State> ends;
  for (SolverKind kind : {SolverKind::newton, SolverKind::lbfgs}) {
    State s = start;
    scene.solver.kind = kind;
    const StepReport r = equilibrate(s, model, 0.1, scene.solver);
    EXPECT_TRUE(r.settled) << r.message;
    EXPECT_LE(r.last.residual.relative, scene.solver.tolerance);
    // Newton counts the zero modes: the pinned translations and one near-zero eigenvalue (the turn
    // about z). More would mean a floppy mechanism (e.g. counter-rotating spheres), and then the
    // minimum would not be unique modulo the rigid motions compared away below.
    // L-BFGS does not count them, and says so with -1 rather than a 0 that would read as none.
    EXPECT_EQ(r.last.zero_modes, kind == SolverKind::newton ? kLoneBodyZeroModes : -1) << r.last.message;
    ends.push_back(std::move(s));
  }
  const DofMap dofs = DofMap::build(ends[0], model);
  const Enthalpy enthalpy(model, 0.1 * model.P_o);
  const Spectrum sp = spectrum(ends[0], dofs, enthalpy, kLoneBodyZeroModes);
  ASSERT_GT(sp.lowest, 0.0);

  // The minimum is unique modulo the rigid motions. Enthalpy: both points lie within |g| / lambda of
  // it, so they differ from its enthalpy by at most |g|^2 / (2 lambda), < 1e-20 here; what remains is
  // round-off, a few hundred ulps of the sum of the terms' magnitudes.
  const Evaluation e0 = enthalpy.evaluate(ends[0], dofs, Need::value);
  const Evaluation e1 = enthalpy.evaluate(ends[1], dofs, Need::value);
  const double g0 = gradient_norm(ends[0], dofs, enthalpy), g1 = gradient_norm(ends[1], dofs, enthalpy);
  EXPECT_LE(std::abs(e0.energy.total() - e1.energy.total()),
            0.5 * (g0 * g0 + g1 * g1) / sp.lowest +
                256.0 * std::numeric_limits<double>::epsilon() * energy_magnitude(e0.energy));
  // Positions modulo the zero modes: after the rigid alignment, the difference the Hessian sees is at
  // most |g_N| / lambda + |g_L| / lambda (first order; the second-order remainder is of relative size
  // |dx| / a, negligible at 1e-11), plus the round-off of coordinates of order 1 (1e-14).
  const Eigen::VectorXd d = sp.visible(tangent_difference(ends[0], aligned(ends[0], ends[1]), dofs));
  const double bound = (g0 + g1) / sp.lowest + 1e-14;
  EXPECT_LE(d.norm(), bound) << "lowest nonzero eigenvalue " << sp.lowest;
  // The load increment did move the body, far beyond that bound: agreement is not trivial.
  EXPECT_GT(sp.visible(tangent_difference(ends[0], aligned(ends[0], start), dofs)).norm(), 1e6 * bound);
}

TEST_P(SolversAgree, ExplicitStepperEndsNearTheNewtonEquilibrium) {
  Scene scene = scene_with(GetParam().overrides);
  const Model model = Model::from_scene(scene);
  State start = build_initial_state(scene, model);
  ASSERT_TRUE(relax_fresh_body(start, model, scene.solver));
  scene.solver.kind = SolverKind::newton;
  State newton = start, expl = start;
  ASSERT_TRUE(equilibrate(newton, model, 0.1, scene.solver).settled);
  const DofMap dofs = DofMap::build(newton, model);
  const Enthalpy enthalpy(model, 0.1 * model.P_o);
  const Spectrum sp = spectrum(newton, dofs, enthalpy, kLoneBodyZeroModes);
  ASSERT_GT(sp.lowest, 0.0);

  // The stepper is gradient descent: its error along the softest mode shrinks by (1 - alpha lambda)
  // per step, so reaching a stop displacement s from the load response takes ~ ln(...) / (alpha
  // lambda) steps. With the default stability cap (alpha = 8.8e-4 = 0.3 / lambda_max) and s = 1e-9
  // the column (lambda = 0.2) needed 46 s. Gradient descent is stable for alpha < 2 / lambda_max; the
  // rotations move with beta = 2 alpha / (5 a^2) = 1.6 alpha, so alpha = 1 / lambda_max keeps every
  // dof below that limit (1.6 < 2) and is 3.4 times faster. s = 1e-7 then took 3e3 (tetrahedron) to
  // 6e3 (column) steps and left the stepper about 1e-3 of the load response away; from the column
  // minimum that the cut-step Newton finds, the bound came to 1.01e-2 of the response (asked below:
  // under 1e-2), so s = 5e-8.
  scene.solver.kind = SolverKind::explicit_stepper;
  scene.solver.explicit_alpha_max = 1.0 / sp.highest;
  scene.solver.explicit_stop_displacement = 5e-8;
  const StepReport r = equilibrate(expl, model, 0.1, scene.solver);
  ASSERT_TRUE(r.settled) << r.message;

  // Same minimum? The stepper stops on displacements, not forces, so judge its end point by its own
  // residual: within the quadratic basin of Newton's minimum, the distance the Hessian sees is at most
  // |g_E| / lambda + |g_N| / lambda (to relative order |dx| / a, the scale on which the springs'
  // and core's curvatures change), and the enthalpy lies above the minimum by at most |g_E|^2 / (2
  // lambda). A different minimum would violate both. The stepper saturates the distance bound
  // (measured 0.97 of it): its error is all along the softest mode, as gradient descent predicts.
  const double gE = gradient_norm(expl, dofs, enthalpy), gN = gradient_norm(newton, dofs, enthalpy);
  const Eigen::VectorXd d = sp.visible(tangent_difference(newton, aligned(newton, expl), dofs));
  const double bound = (gE + gN) / sp.lowest;
  const double nonlinear = 1.0 + bound / model.a;
  EXPECT_LE(d.norm(), bound * nonlinear) << "explicit residual " << r.last.residual.relative;
  const Evaluation en = enthalpy.evaluate(newton, dofs, Need::value);
  const double excess = enthalpy.evaluate(expl, dofs, Need::value).energy.total() - en.energy.total();
  const double roundoff = 256.0 * std::numeric_limits<double>::epsilon() * energy_magnitude(en.energy);
  EXPECT_GE(excess, -roundoff);
  EXPECT_LE(excess, 0.5 * gE * gE / sp.lowest * nonlinear + roundoff);
  // And the comparison is not vacuous: the bound is far below the response to the load increment.
  EXPECT_LT(bound, 1e-2 * sp.visible(tangent_difference(newton, aligned(newton, start), dofs)).norm());
}

INSTANTIATE_TEST_SUITE_P(
    Bodies, SolversAgree,
    ::testing::Values(ElasticCase{"tetrahedron_piston",
                                  {"initial.kind=tetrahedron", "bonds.mode=permanent", "box.Lx=3.5", "box.Ly=3.5"}},
                      ElasticCase{"column_piston",
                                  {"initial.kind=column", "initial.column_layers=4", "bonds.mode=permanent",
                                   "box.Lx=3.5", "box.Ly=3.5"}}),
    [](const ::testing::TestParamInfo<ElasticCase>& info) { return info.param.name; });

// Slab loading of a lone body has no stable equilibrium, so it is not among the bodies above. The
// slab forces are dead loads (+pi a^2 P up on the bottom spheres, down on the top ones, the
// imbalance spread over all so that the centre of mass height holds). Under a rigid tilt theta about a
// horizontal axis through the centre of mass the load potential goes as E_load(0) cos theta, and the
// elastic energy not at all: the compressed, upright body (E_load > 0) is a maximum along both tilts,
// a saddle. The minimum at fixed membership is the body turned over, stretched (E_load < 0, the tilt
// eigenvalue then -E_load / (sum (x^2 + z^2) + N) = 0.0064 k, measured 0.0062 and 0.0064). The
// membership update then swaps the slabs, which poses the same problem again: the passes cycle.
TEST(Equilibrate, NewtonStalledOnKinksIsFinishedByLbfgs) {
  // Twelve bonded spheres squeezed into one layer by the piston: ten contacts end within 5e-10 of
  // touching, at the core's kink, and Newton's trust region collapses there (its semismooth retry
  // takes one kink per iteration). equilibrate must still settle the step, by L-BFGS from the stall.
  Scene scene;
  scene.loading.model = LoadingModel::piston;
  scene.loading.box = BoxMode::fixed;
  scene.bonds.mode = BondMode::permanent;
  const Model model = Model::from_scene(scene);
  const State start = testing::random_cluster(5, model, 12);
  State alone = start;
  const MinimizeSummary newton = minimize_newton(alone, DofMap::build(alone, model),
                                                 Enthalpy(model, 0.1 * model.P_o), NewtonOptions{});
  ASSERT_EQ(newton.termination, Termination::stalled)
      << "the premise, Newton alone stalls here, no longer holds: this test needs another stalling start; "
      << newton.message;
  State s = start;
  const StepReport r = equilibrate(s, model, 0.1, scene.solver);
  EXPECT_TRUE(r.settled) << r.message << r.last.message;
  EXPECT_LE(r.last.residual.relative, scene.solver.tolerance) << r.last.message;
  EXPECT_NE(r.last.message.find("Newton stalled at"), std::string::npos) << r.last.message;
  EXPECT_NEAR(r.last.enthalpy, newton.enthalpy, 1e-12 * std::abs(newton.enthalpy));
}

TEST(SlabLoading, ALoneTetrahedronTurnsOverAndTheSlabsSwap) {
  Scene scene = scene_with({"initial.kind=tetrahedron", "bonds.mode=permanent", "loading.model=slab"});
  const Model model = Model::from_scene(scene);
  State s = build_initial_state(scene, model);
  s.slab = slab_membership(s, model.a);
  ASSERT_EQ(s.slab, (SlabMembership{1, 1, 1, 2}));  // base at the bottom, apex (sphere 3) at the top
  const DofMap dofs = DofMap::build(s, model);
  const Enthalpy enthalpy(model, 0.05 * model.P_o);
  const Evaluation before = enthalpy.evaluate(s, dofs, Need::value);
  EXPECT_GT(before.energy.load, 0.0);
  const MinimizeSummary m = minimize_newton(s, dofs, enthalpy, NewtonOptions{});
  ASSERT_EQ(m.termination, Termination::converged) << m.message;
  EXPECT_TRUE(m.certified) << m.message;
  EXPECT_LT(enthalpy.evaluate(s, dofs, Need::value).energy.load, 0.0);  // stretched
  for (int i = 0; i < 3; ++i) EXPECT_LT(s.position[3].z(), s.position[i].z()) << "the apex went below the base";
  EXPECT_EQ(slab_membership(s, model.a), (SlabMembership{2, 2, 2, 1}));  // the same problem, upside down

  scene.solver.max_passes = 4;
  State again = build_initial_state(scene, model);
  const StepReport r = equilibrate(again, model, 0.05, scene.solver);
  EXPECT_FALSE(r.settled) << r.message;
}

class ImplicitResidual : public ::testing::TestWithParam<SolverKind> {};

// Up to P/P_o = 12.8, where both solvers break bonds whatever their path: to 6.4 they broke 6 and 1
// (L-BFGS on LBFGSpp, session 22), and Newton none while its approach ran on LBFGSpp; to 12.8, 131
// and 121.
TEST_P(ImplicitResidual, SmallBreakableCompactionReaches1e9EveryStep) {
  Scene scene = small_sediment({"pressure.P_1=0.05", "pressure.ratio=2", "pressure.P_max=13", "solver.tolerance=1e-10"});
  scene.solver.kind = GetParam();
  const Model model = Model::from_scene(scene);
  State s = build_initial_state(scene, model);
  int broken = 0;
  for (double p : pressure_steps(scene.pressure)) {
    const StepReport r = equilibrate(s, model, p, scene.solver);
    EXPECT_TRUE(r.settled) << "P/P_o = " << p << ": " << r.message;
    EXPECT_LE(r.last.residual.relative, 1e-9) << "P/P_o = " << p;
    broken += r.broken;
  }
  EXPECT_GT(broken, 0) << "the protocol should break bonds, else this is not a breakable test";
}

INSTANTIATE_TEST_SUITE_P(Solvers, ImplicitResidual, ::testing::Values(SolverKind::newton, SolverKind::lbfgs),
                         [](const ::testing::TestParamInfo<SolverKind>& info) {
                           return std::string(info.param == SolverKind::newton ? "newton" : "lbfgs");
                         });

TEST(ExplicitResidual, IsReportedWhateverItIs) {
  Scene scene = small_sediment({"solver.kind=explicit"});
  const Model model = Model::from_scene(scene);
  State s = build_initial_state(scene, model);
  const StepReport r = equilibrate(s, model, 0.1, scene.solver);
  EXPECT_TRUE(std::isfinite(r.last.residual.relative));
  EXPECT_GT(r.last.residual.force_max, 0.0);
  std::printf("explicit stop rule at P/P_o = 0.1 leaves relative residual %.3g after %d steps\n",
              r.last.residual.relative, r.iterations);
}

TEST(PassReports, OnePerPassWhoseBondChangesAndIterationsAddUpToTheStep) {
  for (const char* kind : {"newton", "lbfgs"}) {
    Scene scene = small_sediment({std::string("solver.kind=") + kind});
    const Model model = Model::from_scene(scene);
    State s = build_initial_state(scene, model);
    std::vector<PassReport> seen;
    const StepReport r =
        equilibrate(s, model, 0.1, scene.solver, {}, [&](const PassReport& at) { seen.push_back(at); });
    SCOPED_TRACE(kind);
    ASSERT_TRUE(r.settled) << r.message;
    ASSERT_EQ(static_cast<int>(seen.size()), r.passes);
    ASSERT_GT(r.passes, 1) << "a single pass would not show that passes are told apart";
    int created = 0, broken = 0, iterations = 0;
    for (std::size_t k = 0; k < seen.size(); ++k) {
      EXPECT_EQ(seen[k].pass, static_cast<int>(k) + 1);
      created += seen[k].created;
      broken += seen[k].broken;
      iterations += seen[k].minimization.iterations;
    }
    EXPECT_EQ(created, r.created);
    EXPECT_EQ(broken, r.broken);
    EXPECT_EQ(iterations, r.iterations);
    EXPECT_EQ(seen.back().created + seen.back().broken, 0) << "the settling pass changes nothing";
    EXPECT_EQ(seen.back().minimization.residual.relative, r.last.residual.relative);
  }
}

// A pressure's later passes start from an equilibrium plus the bonds one pass changed: Newton alone
// there, unless solver.lbfgs_approach_after_bond_pass (lbfgs_approach_from = 0 makes every pass
// eligible, so the switch alone decides).
TEST(LbfgsApproach, RunsInAPressuresFirstPassOnlyUnlessAskedForLaterPassesToo) {
  for (bool later : {false, true}) {
    Scene scene = small_sediment({"solver.kind=newton", "solver.lbfgs_approach_from=0",
                                  std::string("solver.lbfgs_approach_after_bond_pass=") + (later ? "true" : "false")});
    const Model model = Model::from_scene(scene);
    State s = build_initial_state(scene, model);
    std::vector<PassReport> seen;
    const StepReport r =
        equilibrate(s, model, 0.1, scene.solver, {}, [&](const PassReport& at) { seen.push_back(at); });
    SCOPED_TRACE(later ? "approach in later passes too" : "first pass only");
    ASSERT_TRUE(r.settled) << r.message;
    ASSERT_GT(seen.size(), 1u);
    const auto approached = [](const PassReport& p) {
      return p.minimization.message.find("after L-BFGS") != std::string::npos;
    };
    EXPECT_TRUE(approached(seen.front())) << seen.front().minimization.message;
    for (std::size_t k = 1; k < seen.size(); ++k)
      EXPECT_EQ(approached(seen[k]), later) << "pass " << k + 1 << ": " << seen[k].minimization.message;
  }
}

TEST(StepProgressReport, FollowsEveryAcceptedIterationOfEveryPass) {
  for (const char* kind : {"newton", "lbfgs", "explicit"}) {
    Scene scene = small_sediment({std::string("solver.kind=") + kind});
    const Model model = Model::from_scene(scene);
    State s = build_initial_state(scene, model);
    std::vector<StepProgress> seen;
    const StepReport r = equilibrate(s, model, 0.1, scene.solver, [&](const StepProgress& at) { seen.push_back(at); });
    ASSERT_FALSE(seen.empty()) << kind;
    for (std::size_t k = 0; k < seen.size(); ++k) {
      EXPECT_EQ(seen[k].iterations, static_cast<int>(k) + 1) << kind;
      if (k > 0) {
        EXPECT_GE(seen[k].pass, seen[k - 1].pass) << kind;
      }
      EXPECT_LE(seen[k].pass, r.passes) << kind;
    }
    if (std::string(kind) == "explicit") {
      EXPECT_EQ(static_cast<int>(seen.size()), r.iterations);
      EXPECT_EQ(seen.back().residual, -1.0);
      EXPECT_GT(seen.back().max_move, 0.0);
    } else {
      EXPECT_GT(seen.front().residual, seen.back().residual) << kind;
      EXPECT_EQ(seen.back().max_move, -1.0);
    }
    // Newton reports each accepted step, so the count is the step's; its last report is the state it ended in.
    if (std::string(kind) == "newton") {
      EXPECT_EQ(static_cast<int>(seen.size()), r.iterations);
      EXPECT_GT(seen.back().pass, 1) << "a fresh body should need more than one pass";
    }
  }
}

// The L-BFGS approach runs where a minimization starts far from equilibrium (above
// solver.lbfgs_approach_from), within its budget of evaluations per dof, and nowhere else.
TEST(LbfgsApproach, RunsOnAFreshSedimentWithinItsBudgetAndNotNearEquilibrium) {
  auto with = [](std::vector<std::string> extra) {
    extra.insert(extra.begin(), "solver.kind=newton");
    return small_sediment(extra);
  };
  auto approach_evaluations = [](const std::string& message) {
    const auto at = message.find("L-BFGS down to");
    if (at == std::string::npos) return -1;
    const auto in = message.find(" in ", at);
    return std::stoi(message.substr(in + 4));
  };
  // One pass from the fresh sediment: the approach runs, and stops at its budget (this first pass
  // needs 932 L-BFGS evaluations to reach 1e-2 without one, 1451 without the preconditioner;
  // measured in session 15), then Newton converges.
  for (const double budget : {1.0, 4.0}) {
    const Scene scene = with({"solver.max_passes=1", fmt::format("solver.lbfgs_approach_budget={}", budget)});
    const Model model = Model::from_scene(scene);
    State s = build_initial_state(scene, model);
    const int dofs = DofMap::build(s, model).size;
    const StepReport r = equilibrate(s, model, 0.1, scene.solver);
    const int used = approach_evaluations(r.last.message);
    ASSERT_GT(used, 0) << r.last.message;
    // + 1: minimize_lbfgs evaluates the state it returns once more, for the report (LbfgsOptions).
    EXPECT_LE(used, static_cast<int>(std::ceil(budget * dofs)) + 1) << r.last.message;
    EXPECT_GT(used, static_cast<int>(std::ceil(budget * dofs)) / 2) << r.last.message;
    EXPECT_EQ(r.last.termination, Termination::converged) << r.last.message;
  }
  // A threshold above the start: Newton alone, exactly as with the approach switched off.
  {
    const Scene off = with({"solver.max_passes=1", "solver.lbfgs_approach=0"});
    const Scene above = with({"solver.max_passes=1", "solver.lbfgs_approach_from=1e300"});
    const Model model = Model::from_scene(off);
    State a = build_initial_state(off, model), b = a;
    const StepReport ra = equilibrate(a, model, 0.1, off.solver);
    const StepReport rb = equilibrate(b, model, 0.1, above.solver);
    EXPECT_EQ(approach_evaluations(rb.last.message), -1) << rb.last.message;
    EXPECT_EQ(ra.iterations, rb.iterations);
    EXPECT_EQ(a.position, b.position);
  }
  // A settled state under the next pressure starts near equilibrium (relative residual ~0.2): no approach.
  {
    const Scene scene = with({});
    const Model model = Model::from_scene(scene);
    State s = build_initial_state(scene, model);
    const StepReport first = equilibrate(s, model, 0.1, scene.solver);
    ASSERT_TRUE(first.settled) << first.message;
    const StepReport next = equilibrate(s, model, 0.126, scene.solver);
    EXPECT_TRUE(next.settled) << next.message;
    EXPECT_EQ(approach_evaluations(next.last.message), -1) << next.last.message;
  }
}

// solver.lbfgs_memory reaches NLopt: the same start, two memories, two paths, both converged.
// solver.newton_patience: a first pass on which Newton is still above solver.lbfgs_approach after
// that many iterations hands over to L-BFGS (budget solver.lbfgs_takeover_budget per dof), then
// Newton again, in turn. The fresh sediment's first pass without the approach is such a pass: Newton
// alone crawls through its collapse for hundreds of iterations.
TEST(NewtonPatience, HandsASlowFirstPassToLbfgsWithinItsBudget) {
  auto first_pass = [](const std::string& patience, double budget) {
    const Scene scene = small_sediment({"solver.kind=newton", "solver.max_passes=1", "solver.lbfgs_approach_from=1e300",
                                        "solver.newton_patience=" + patience,
                                        fmt::format("solver.lbfgs_takeover_budget={}", budget)});
    const Model model = Model::from_scene(scene);
    State s = build_initial_state(scene, model);
    const int dofs = DofMap::build(s, model).size;
    return std::make_pair(equilibrate(s, model, 0.1, scene.solver), dofs);
  };
  const auto [alone, dofs] = first_pass("0", 0.5);
  ASSERT_EQ(alone.last.termination, Termination::converged) << alone.last.message;
  EXPECT_EQ(alone.last.message.find("after L-BFGS"), std::string::npos) << alone.last.message;
  ASSERT_GT(alone.iterations, 40) << "Newton alone should be slow here, or the take-over is not exercised";

  const double budget = 0.5;
  const auto [taken_over, unused] = first_pass("10", budget);
  const std::string& m = taken_over.last.message;
  EXPECT_EQ(taken_over.last.termination, Termination::converged) << m;
  ASSERT_NE(m.find("after L-BFGS"), std::string::npos) << m;
  // "(after L-BFGS down to R in E evaluations)" or "(after L-BFGS in K runs, the last down to R, E
  // evaluations in all)".
  std::smatch hit;
  int runs = 1, evaluations = 0;
  if (std::regex_search(m, hit, std::regex(R"(L-BFGS in (\d+) runs)"))) runs = std::stoi(hit[1]);
  ASSERT_TRUE(std::regex_search(m, hit, std::regex(R"((\d+) evaluations( in all)?\))"))) << m;
  evaluations = std::stoi(hit[1]);
  EXPECT_GT(evaluations, 0) << m;
  // + 1 per run: minimize_lbfgs evaluates the state it returns once more, for the report.
  EXPECT_LE(evaluations, runs * (static_cast<int>(std::ceil(budget * dofs)) + 1)) << m;
  // Each take-over restarts Newton; the message counts every run's iterations, as the step does.
  ASSERT_TRUE(std::regex_search(m, hit, std::regex(R"(Newton in (\d+) runs, (\d+) iterations in all)"))) << m;
  EXPECT_GE(std::stoi(hit[1]), runs + 1) << m;  // one after each take-over
  const int newton_iterations = std::stoi(hit[2]);
  EXPECT_LT(newton_iterations, taken_over.last.iterations) << "the pass's count adds L-BFGS's: " << m;
  ASSERT_TRUE(std::regex_search(m, hit, std::regex(R"(after (\d+) iterations)"))) << m;
  EXPECT_LT(std::stoi(hit[1]), newton_iterations) << "the last run alone: " << m;
}

// Where Newton is below solver.lbfgs_approach within its patience, nothing changes: the same
// iterations and the same state, bit for bit, as Newton alone. A later pass never hands over.
TEST(NewtonPatience, ChangesNothingWhereNewtonIsQuickOrThePassIsNotTheFirst) {
  Scene scene = small_sediment({"solver.kind=newton"});
  const Model model = Model::from_scene(scene);
  State settled = build_initial_state(scene, model);
  ASSERT_TRUE(equilibrate(settled, model, 0.1, scene.solver).settled);
  auto next_pressure = [&](const std::string& patience) {
    Scene with = small_sediment({"solver.kind=newton", "solver.newton_patience=" + patience});
    State s = settled;
    std::vector<PassReport> seen;
    const StepReport r =
        equilibrate(s, model, 0.2, with.solver, {}, [&](const PassReport& at) { seen.push_back(at); });
    return std::make_tuple(r, s, seen);
  };
  const auto [r0, s0, seen0] = next_pressure("0");
  // 1: every pass that needs more than one iteration meets its patience.
  const auto [r1, s1, seen1] = next_pressure("1000");
  ASSERT_TRUE(r0.settled) << r0.message;
  EXPECT_EQ(r0.iterations, r1.iterations);
  EXPECT_EQ(s0.position, s1.position);
  EXPECT_EQ(s0.orientation, s1.orientation);
  ASSERT_GT(seen0.size(), 1u) << "a single pass would not show that later passes are left alone";
  const auto [r2, s2, seen2] = next_pressure("1");
  for (std::size_t k = 1; k < seen2.size(); ++k)
    EXPECT_EQ(seen2[k].minimization.message.find("after L-BFGS"), std::string::npos)
        << "pass " << k + 1 << ": " << seen2[k].minimization.message;
}

// A packing whose barrier already makes the core more than 1e4 times stiffer than the springs at a
// pass's start is left to Newton alone (L-BFGS crawls there, and a Newton stopped and restarted
// loses its trust radius): the same iterations and state, bit for bit, as without take-overs.
TEST(NewtonPatience, LeavesAStiffPackingToNewtonAlone) {
  const Scene scene = small_sediment({"solver.kind=newton"});
  const Model model = Model::from_scene(scene);
  State pressed = build_initial_state(scene, model);
  for (const double p : {0.1, 1.0, 10.0, 100.0, 1000.0}) ASSERT_TRUE(equilibrate(pressed, model, p, scene.solver).settled);
  const DofMap dofs = DofMap::build(pressed, model);
  const double max_overlap = Enthalpy(model, 1000.0 * model.P_o).evaluate(pressed, dofs, Need::value).max_overlap;
  ASSERT_GT(lbfgs_stiffness(pressed, dofs, model, max_overlap), 1e4 * lbfgs_stiffness(pressed, dofs, model, 0.0))
      << "the packing is not stiff enough to exercise the rule (max overlap " << max_overlap << ")";
  auto next_pressure = [&](const std::string& patience) {
    const Scene with = small_sediment({"solver.kind=newton", "solver.max_passes=1", "solver.newton_patience=" + patience});
    State s = pressed;
    const StepReport r = equilibrate(s, model, 3000.0, with.solver);
    return std::make_pair(r, s);
  };
  const auto [r0, s0] = next_pressure("0");
  const auto [r1, s1] = next_pressure("1");
  ASSERT_GT(r0.iterations, 1) << "a one-iteration pass would not show that patience 1 was set aside";
  EXPECT_EQ(r1.last.message.find("after L-BFGS"), std::string::npos) << r1.last.message;
  EXPECT_EQ(r0.iterations, r1.iterations);
  EXPECT_EQ(s0.position, s1.position);
  EXPECT_EQ(s0.orientation, s1.orientation);
}

TEST(LbfgsMemory, TheSceneKeyChangesThePath) {
  std::vector<int> iterations;
  for (const char* memory : {"solver.lbfgs_memory=3", "solver.lbfgs_memory=10"}) {
    const Scene scene = small_sediment({"solver.kind=lbfgs", "solver.max_passes=1", memory});
    const Model model = Model::from_scene(scene);
    State s = build_initial_state(scene, model);
    const StepReport r = equilibrate(s, model, 0.1, scene.solver);
    EXPECT_EQ(r.last.termination, Termination::converged) << memory << ": " << r.last.message;
    iterations.push_back(r.iterations);
  }
  EXPECT_NE(iterations[0], iterations[1]);
}

struct ZeroModeCase {
  std::string name;
  std::vector<std::string> overrides;
};
void PrintTo(const ZeroModeCase& c, std::ostream* os) { *os << c.name; }
class ZeroModes : public ::testing::TestWithParam<ZeroModeCase> {};

TEST_P(ZeroModes, BothImplicitSolversConverge) {
  for (SolverKind kind : {SolverKind::newton, SolverKind::lbfgs}) {
    Scene scene = scene_with(GetParam().overrides);
    scene.solver.kind = kind;
    const Model model = Model::from_scene(scene);
    State s = build_initial_state(scene, model);
    const StepReport r = equilibrate(s, model, 0.1, scene.solver);
    EXPECT_TRUE(r.settled) << (kind == SolverKind::newton ? "newton: " : "lbfgs: ") << r.message;
    EXPECT_LE(r.last.residual.relative, scene.solver.tolerance);
    if (kind == SolverKind::newton) {
      EXPECT_TRUE(r.last.certified) << r.last.message;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cases, ZeroModes,
    ::testing::Values(
        ZeroModeCase{"single_free_sphere", {"system.N=1", "initial.N_a=1", "bonds.mode=none"}},
        ZeroModeCase{"two_bonded_spheres", {"initial.kind=two_spheres", "bonds.mode=permanent"}},
        // A gas at phi = 0.3 compacted to jamming in one minimization: Newton needs 470 to 570 accepted
        // steps (measured for trust radii 0.02 to 1 and several acceptance rules: one step or a few per
        // contact that opens or closes on the way), L-BFGS 740; the default cap of 500 steps ends it
        // at relative residual 8. 2000 leaves a factor 3.5 (tests/solve/test_newton_packing.cpp).
        ZeroModeCase{"packing_with_rattlers",
                     {"initial.kind=random", "system.N=60", "initial.phi=0.3", "bonds.mode=none", "box.Lx=4",
                      "box.Ly=4", "solver.max_iterations=2000"}}),
    [](const ::testing::TestParamInfo<ZeroModeCase>& info) { return info.param.name; });

}  // namespace
}  // namespace oedo

namespace oedo {
namespace {

// solver.barrier_duals reaches Newton: from one settled state, a tenfold load (contacts pressed deep
// into the hard-limit barrier) takes another path with the duals off (a run is deterministic, so
// without an effect of the setting both would be bit for bit the same; the iteration counts alone
// can coincide), and both ends are equilibria of the same enthalpy.
TEST(BarrierDualsSetting, ReachesNewtonAndKeepsTheEquilibrium) {
  Scene scene = small_sediment({"solver.kind=newton", "solver.max_passes=1"});
  const Model model = Model::from_scene(scene);
  State start = build_initial_state(scene, model);
  ASSERT_EQ(equilibrate(start, model, 10.0, scene.solver).last.termination, Termination::converged);
  StepReport report[2];
  State end[2];
  for (bool duals : {false, true}) {
    Scene s = small_sediment({"solver.kind=newton", "solver.max_passes=1",
                              fmt::format("solver.barrier_duals={}", duals ? "true" : "false")});
    EXPECT_EQ(s.solver.barrier_duals, duals);
    State state = start;
    report[duals] = equilibrate(state, model, 100.0, s.solver);
    end[duals] = state;
    EXPECT_EQ(report[duals].last.termination, Termination::converged) << report[duals].last.message;
    EXPECT_GT(report[duals].observed.max_overlap, model.barrier_onset) << "contacts in the barrier";
  }
  EXPECT_TRUE(report[0].iterations != report[1].iterations || end[0].position != end[1].position)
      << "the same path with and without the duals";
  EXPECT_NEAR(report[1].last.enthalpy, report[0].last.enthalpy, 1e-9 * std::abs(report[0].last.enthalpy));
}

}  // namespace
}  // namespace oedo
