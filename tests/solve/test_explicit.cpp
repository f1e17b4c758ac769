// The explicit reference stepper (paper Sec. II F-G): it relaxes to the L-BFGS minimum as far as
// its displacement rule allows, the rule fires as stated, alpha respects its cap, overlaps never
// pass the hard limit, the dofs follow new bonds, and two runs are bit for bit identical.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <numbers>

#include "oedo/solve/explicit_stepper.hpp"
#include "oedo/solve/lbfgs.hpp"
#include "oedo/solve/residual.hpp"
#include "support/random_cluster.hpp"

namespace oedo {
namespace {

Model model_for(LoadingModel loading, BondMode bonds) {
  Scene scene;
  scene.loading.model = loading;
  scene.bonds.mode = bonds;
  return Model::from_scene(scene);
}

// Two spheres lying side by side along x between the piston walls (a pair standing on end is a
// saddle: a dumbbell between frictionless walls falls over), each touching both walls, tied by
// four springs between mirrored pins 70 degrees off the pair's axis (stretched, so the joint is
// stiff). Sphere 1 may be turned by `tilt`, which sets torques and lateral forces going.
State two_bonded_spheres(const Model& m, double overlap, double wall_overlap, double tilt) {
  State s;
  s.box.length = Eigen::Vector3d(3.2, 3.2, 0.0);
  s.position = {Eigen::Vector3d(1.0, 1.6, 1.0), Eigen::Vector3d(1.0 + 2 * m.a - overlap, 1.6, 1.0)};
  s.orientation = {Eigen::Quaterniond::Identity(),
                   Eigen::Quaterniond(Eigen::AngleAxisd(tilt, Eigen::Vector3d(0.3, 1.0, 0.2).normalized()))};
  s.aggregate = {0, 0};
  s.pins_per_sphere = 4;
  const double polar = 70.0 * std::numbers::pi / 180.0;
  std::vector<Eigen::Vector3d> pins;
  for (int side : {1, -1})
    for (int k = 0; k < 4; ++k)
      pins.push_back(Eigen::Vector3d(side * std::cos(polar), std::sin(polar) * std::cos(k * std::numbers::pi / 2),
                                     std::sin(polar) * std::sin(k * std::numbers::pi / 2)));
  s.set_pins(std::move(pins));
  s.bonds = BondList(2, 4);
  for (int p = 0; p < 4; ++p) s.bonds.add({0, p, 1, p});
  s.has_walls = true;
  s.walls = {1.0 - m.a + wall_overlap, 1.0 + m.a - wall_overlap};
  return s;
}

// Quantities blind to the zero modes (lateral drift, a rigid shift of walls and spheres along z,
// rigid turns of the pair): heights above the bottom wall and the wall gap, set by translations
// alone, and every spring's length, which also depends on the rotations.
std::vector<double> heights(const State& s) {
  return {s.position[0].z() - s.walls.bottom, s.position[1].z() - s.walls.bottom, s.walls.height()};
}
std::vector<double> spring_lengths(const State& s, const Model& m) {
  std::vector<double> v;
  for (const Bond& b : s.bonds.bonds()) v.push_back(bond_length(s, b, m.a));
  return v;
}

double max_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) d = std::max(d, std::abs(a[k] - b[k]));
  return d;
}

struct Reference {
  State state;
  double softest_translation = 0.0;  ///< smallest nonzero eigenvalue of the Hessian's translation and wall block
};

Reference lbfgs_minimum(const State& start, const Model& m, double pressure) {
  Reference r{start, 0.0};
  const DofMap dofs = DofMap::build(start, m);
  const MinimizeSummary sum = minimize_lbfgs(r.state, dofs, Enthalpy(m, pressure), LbfgsOptions{});
  EXPECT_EQ(sum.termination, Termination::converged) << sum.message;
  const Eigen::MatrixXd h(Enthalpy(m, pressure).evaluate(r.state, dofs, Need::hessian).hessian(dofs.size));
  const Eigen::VectorXd all = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(h).eigenvalues();
  EXPECT_GT(all.minCoeff(), -1e-8 * all.maxCoeff()) << "the L-BFGS point is not a minimum";
  std::vector<int> keep;
  for (int t : dofs.translation)
    for (int c = 0; c < 3; ++c) keep.push_back(t + c);
  keep.push_back(dofs.wall_bottom);
  keep.push_back(dofs.wall_top);
  Eigen::MatrixXd block(keep.size(), keep.size());
  for (std::size_t i = 0; i < keep.size(); ++i)
    for (std::size_t j = 0; j < keep.size(); ++j) block(i, j) = h(keep[i], keep[j]);
  const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(block).eigenvalues();
  for (int k = 0; k < ev.size(); ++k)
    if (ev[k] > 1e-8 * ev.maxCoeff()) {
      r.softest_translation = ev[k];
      break;
    }
  return r;
}

// The rule stops once every sphere and wall moves less than d per step at alpha = alpha_max, i.e.
// once each of the four translational forces is below d / alpha_max. Linearized about the minimum
// (translations only: the rule does not look at rotations), such forces leave the heights within
// 2 * 2 d / (alpha_max lambda_min) of it: that is what the rule allows. Spring lengths also depend
// on the rotations, which the rule does not bound; they are measured and must only not get worse.
TEST(ExplicitTwoSpheres, MatchesLbfgsWithinWhatTheStopRuleAllows) {
  const Model m = model_for(LoadingModel::piston, BondMode::permanent);
  const double pressure = 0.1 * m.P_o;
  const State start = two_bonded_spheres(m, 0.01, 0.045, 0.1);
  const Reference ref = lbfgs_minimum(start, m, pressure);
  ASSERT_GT(ref.softest_translation, 0.0);

  State s = start;
  ExplicitOptions options;
  int moved_far = 0;
  options.on_step = [&](const ExplicitStep& st) { moved_far += st.max_move >= options.stop_displacement; };
  const ExplicitResult r = relax_explicit(s, m, pressure, options);
  ASSERT_EQ(r.summary.termination, Termination::converged) << r.summary.message;
  EXPECT_GT(moved_far, 0) << "the start was already quiet: the comparison would be vacuous";

  const double force_allowed = std::sqrt(4.0) * options.stop_displacement / r.alpha_max;
  const double allowed = 2.0 * force_allowed / ref.softest_translation;
  const double height_error = max_difference(heights(s), heights(ref.state));
  const double spring_error = max_difference(spring_lengths(s, m), spring_lengths(ref.state, m));
  RecordProperty("explicit_steps", r.summary.iterations);
  RecordProperty("height_error", std::to_string(height_error));
  RecordProperty("height_bound", std::to_string(allowed));
  RecordProperty("spring_error", std::to_string(spring_error));
  RecordProperty("relative_residual_left", std::to_string(r.summary.residual.relative));
  EXPECT_LE(height_error, allowed);
  EXPECT_LT(height_error, 0.1 * max_difference(heights(start), heights(ref.state)));
  EXPECT_LE(spring_error, max_difference(spring_lengths(start, m), spring_lengths(ref.state, m)));
}

// With the displacement threshold tightened, the same stepper lands on the L-BFGS minimum: its
// fixed point is the equilibrium, whatever the paper's threshold lets it stop short of. Torques
// relax only as far as the translations let the rule run on (it ignores rotations).
TEST(ExplicitTwoSpheres, TightStopRuleReachesTheLbfgsMinimum) {
  const Model m = model_for(LoadingModel::piston, BondMode::permanent);
  const double pressure = 0.1 * m.P_o;
  const State start = two_bonded_spheres(m, 0.01, 0.045, 0.1);
  const Reference ref = lbfgs_minimum(start, m, pressure);
  State s = start;
  ExplicitOptions options;
  options.stop_displacement = 1e-10;
  const ExplicitResult r = relax_explicit(s, m, pressure, options);
  ASSERT_EQ(r.summary.termination, Termination::converged) << r.summary.message;
  RecordProperty("explicit_steps", r.summary.iterations);
  RecordProperty("relative_residual_left", std::to_string(r.summary.residual.relative));
  EXPECT_LT(max_difference(heights(s), heights(ref.state)), 1e-6);
  EXPECT_LT(max_difference(spring_lengths(s, m), spring_lengths(ref.state, m)), 1e-5);
  EXPECT_LT(r.summary.residual.force_max / (std::numbers::pi * m.a * m.a * pressure), 1e-5);
}

TEST(ExplicitStopRule, FiresAfterTheStatedNumberOfQuietSteps) {
  const Model m = model_for(LoadingModel::piston, BondMode::permanent);
  State s = two_bonded_spheres(m, 0.01, 0.045, 0.1);
  std::vector<ExplicitStep> steps;
  ExplicitOptions options;
  options.on_step = [&](const ExplicitStep& st) { steps.push_back(st); };
  const ExplicitResult r = relax_explicit(s, m, 0.1 * m.P_o, options);
  ASSERT_EQ(r.summary.termination, Termination::converged);
  ASSERT_GT(static_cast<int>(steps.size()), options.stop_steps);
  EXPECT_EQ(static_cast<int>(steps.size()), r.summary.iterations);
  const int n = static_cast<int>(steps.size());
  for (int k = n - options.stop_steps; k < n; ++k) {
    EXPECT_LT(steps[k].max_move, options.stop_displacement);
    EXPECT_LT(steps[k].mean_move, options.stop_displacement);
  }
  const ExplicitStep& before = steps[n - options.stop_steps - 1];
  EXPECT_TRUE(before.max_move >= options.stop_displacement || before.mean_move >= options.stop_displacement);
  EXPECT_NE(r.summary.message.find("displacement rule"), std::string::npos) << r.summary.message;
  EXPECT_NE(r.summary.message.find("not a force tolerance"), std::string::npos);
  // The residual reported is the one left at the returned state.
  const DofMap dofs = DofMap::build(s, m);
  const Evaluation ev = Enthalpy(m, 0.1 * m.P_o).evaluate(s, dofs, Need::gradient);
  EXPECT_DOUBLE_EQ(measure_residual(ev.gradient, dofs, residual_scales(s, m, 0.1 * m.P_o)).relative,
                   r.summary.residual.relative);
}

TEST(ExplicitStopRule, StepCapIsNotConvergence) {
  const Model m = model_for(LoadingModel::piston, BondMode::permanent);
  State s = two_bonded_spheres(m, 0.01, 0.045, 0.1);
  ExplicitOptions options;
  options.max_steps = 10;
  const ExplicitResult r = relax_explicit(s, m, 0.1 * m.P_o, options);
  EXPECT_EQ(r.summary.termination, Termination::max_iterations);
  EXPECT_EQ(r.summary.iterations, 10);
}

// Large forces at the start (stretched random bonds, high pressure) make the a/10 move cap set
// alpha; later steps sit at the cap alpha_max. Neither may exceed alpha_max.
TEST(ExplicitAlpha, NeverExceedsAlphaMax) {
  const Model m = model_for(LoadingModel::piston, BondMode::breakable);
  for (double cap : {0.0, 4e-3}) {
    State s = testing::random_cluster(3, m);
    ExplicitOptions options;
    options.alpha_max = cap;
    options.max_steps = 3000;
    int capped_by_move = 0, at_alpha_max = 0;
    double largest = 0.0;
    const double alpha_max = cap > 0 ? cap : default_alpha_max(m, s.pins_per_sphere);
    options.on_step = [&](const ExplicitStep& st) {
      largest = std::max(largest, st.alpha);
      EXPECT_LE(st.alpha, alpha_max) << "step " << st.step;
      if (st.alpha < alpha_max && st.halvings == 0) {
        ++capped_by_move;
        EXPECT_NEAR(st.max_move, options.move_cap, 1e-12) << "step " << st.step;
      }
      at_alpha_max += st.alpha == alpha_max;
    };
    const ExplicitResult r = relax_explicit(s, m, 3.0 * m.P_o, options);
    EXPECT_NE(r.summary.termination, Termination::failure) << r.summary.message;
    EXPECT_DOUBLE_EQ(r.alpha_max, alpha_max);
    EXPECT_EQ(r.largest_alpha, largest);
    EXPECT_GT(capped_by_move, 0) << "cap " << cap;
    EXPECT_GT(at_alpha_max, 0) << "cap " << cap;
  }
}

TEST(ExplicitAlpha, DefaultIsTheGershgorinBound) {
  const Model m = model_for(LoadingModel::piston, BondMode::breakable);
  const double bundle = m.k * 200 * m.l_a / (4 * m.a);
  EXPECT_DOUBLE_EQ(default_alpha_max(m, 200), 1.0 / (12.0 * (m.k_c + bundle)));
  const Model frictionless = model_for(LoadingModel::piston, BondMode::none);
  EXPECT_DOUBLE_EQ(default_alpha_max(frictionless, 200), 1.0 / (12.0 * frictionless.k_c));
}

// Overlaps start just below the hard limit and a high pressure drives the walls in: steps that
// would cross the limit must be cut (alpha halved), and no accepted state may pass it.
TEST(ExplicitHardLimit, MovesNeverPassTheLimit) {
  const Model m = model_for(LoadingModel::piston, BondMode::breakable);
  int halvings = 0;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    State s = testing::random_cluster(seed, m, 6, 0.044, 0.049);
    double lo = s.position[0].z(), hi = lo;
    for (const auto& x : s.position) {
      lo = std::min(lo, x.z());
      hi = std::max(hi, x.z());
    }
    s.walls = {lo - m.a + 0.046, hi + m.a - 0.046};
    ExplicitOptions options;
    options.max_steps = 400;
    double worst = 0.0;
    options.on_step = [&](const ExplicitStep& st) {
      const Evaluation ev = Enthalpy(m, 0.0).evaluate(*st.state, DofMap::build(*st.state, m), Need::value);
      EXPECT_TRUE(ev.feasible) << "step " << st.step;
      worst = std::max(worst, ev.max_overlap);
    };
    const ExplicitResult r = relax_explicit(s, m, 50.0 * m.P_o, options);
    EXPECT_NE(r.summary.termination, Termination::failure) << r.summary.message;
    EXPECT_LT(worst, m.delta_max);
    halvings += r.halvings;
  }
  EXPECT_GT(halvings, 0) << "no step reached the limit: the halving was not exercised";
}

// Sphere 1 starts unbonded with a free pin facing a free pin of sphere 0 closer than l_a: the
// first bond pass ties them, and sphere 1 must gain rotation dofs from then on.
TEST(ExplicitBonds, DofsFollowANewBond) {
  const Model m = model_for(LoadingModel::piston, BondMode::breakable);
  State s = two_bonded_spheres(m, 0.01, 0.01, 0.0);
  s.bonds = BondList(2, 4);
  std::vector<Eigen::Vector3d> pins = s.pins();
  pins[0] = Eigen::Vector3d(1, 0, 0);  // facing across the contact: 0.01 apart, within l_a
  pins[4] = Eigen::Vector3d(-1, 0, 0);
  s.set_pins(std::move(pins));
  ASSERT_EQ(DofMap::build(s, m).rotating_spheres(), 0);
  int first_rotating_step = -1;
  ExplicitOptions options;
  options.max_steps = 50;
  options.on_step = [&](const ExplicitStep& st) {
    if (first_rotating_step < 0 && DofMap::build(*st.state, m).rotating_spheres() == 2) first_rotating_step = st.step;
  };
  const ExplicitResult r = relax_explicit(s, m, 0.1 * m.P_o, options);
  EXPECT_NE(r.summary.termination, Termination::failure) << r.summary.message;
  EXPECT_EQ(first_rotating_step, 1);
  EXPECT_GT(r.bonds.created, 0);
}

TEST(ExplicitDeterminism, TwoRunsAreBitIdentical) {
  const Model m = model_for(LoadingModel::piston, BondMode::breakable);
  const State start = testing::random_cluster(5, m);
  ExplicitOptions options;
  options.max_steps = 2000;
  State a = start, b = start;
  const ExplicitResult ra = relax_explicit(a, m, 3.0 * m.P_o, options);
  const ExplicitResult rb = relax_explicit(b, m, 3.0 * m.P_o, options);
  EXPECT_EQ(ra.summary.iterations, rb.summary.iterations);
  EXPECT_EQ(ra.summary.enthalpy, rb.summary.enthalpy);
  EXPECT_EQ(ra.bonds.created, rb.bonds.created);
  EXPECT_EQ(ra.bonds.broken, rb.bonds.broken);
  EXPECT_EQ(a.position, b.position);
  for (int i = 0; i < a.size(); ++i) EXPECT_EQ(a.orientation[i].coeffs(), b.orientation[i].coeffs());
  EXPECT_EQ(a.walls.bottom, b.walls.bottom);
  EXPECT_EQ(a.walls.top, b.walls.top);
  EXPECT_EQ(a.bonds.bonds(), b.bonds.bonds());
  EXPECT_NE(a.position, start.position);
}

TEST(ExplicitSlab, MembershipFollowsTheSpheres) {
  const Model m = model_for(LoadingModel::slab, BondMode::breakable);
  State s = testing::random_cluster(2, m);
  ExplicitOptions options;
  options.max_steps = 500;
  options.on_step = [&](const ExplicitStep& st) {
    EXPECT_EQ(st.state->slab, slab_membership(*st.state, m.a)) << "step " << st.step;
  };
  const ExplicitResult r = relax_explicit(s, m, 3.0 * m.P_o, options);
  EXPECT_NE(r.summary.termination, Termination::failure) << r.summary.message;
  EXPECT_GE(r.slab_changes, 0);
}

// The box strain moves like a body: its far face by alpha F_eps / L, inside the same move cap.
TEST(ExplicitBulk, BoxStrainFollowsThePressureWithinTheMoveCap) {
  Scene scene;
  scene.loading.model = LoadingModel::bulk;
  scene.loading.box = BoxMode::iso;
  scene.bonds.mode = BondMode::none;
  const Model m = Model::from_scene(scene);
  State s = testing::random_cluster(1, m, 16);
  s.bonds = BondList(s.size(), s.pins_per_sphere);
  const double volume = s.box.length.prod();
  ExplicitOptions options;
  options.max_steps = 3000;
  double largest = 0.0;
  options.on_step = [&](const ExplicitStep& st) { largest = std::max(largest, st.max_move); };
  const ExplicitResult r = relax_explicit(s, m, 10.0 * m.P_o, options);
  EXPECT_NE(r.summary.termination, Termination::failure) << r.summary.message;
  EXPECT_LE(largest, options.move_cap * (1 + 1e-12));
  EXPECT_LT(s.box.length.prod(), 0.9 * volume);
  EXPECT_DOUBLE_EQ(s.box.length.x(), s.box.length.z());
}

TEST(ExplicitOptionsValidation, NamesTheField) {
  ExplicitOptions o;
  std::string why;
  EXPECT_TRUE(o.is_valid(&why));
  o.stop_steps = 0;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("stop_steps"), std::string::npos);
  o = {};
  o.alpha_max = -1.0;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("alpha_max"), std::string::npos);
}

}  // namespace
}  // namespace oedo
