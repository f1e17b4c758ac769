// Saddles and certification: a column of three frictionless spheres under the piston is a saddle
// (sliding sideways lowers P A H). Newton must leave it, from next to it or exactly on it, and
// certify the minimum it reaches; with escapes disabled it must report the saddle, never a
// minimum. hessian_inertia is also checked directly on matrices of known inertia.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <limits>
#include <utility>

#include "oedo/energy/enthalpy.hpp"
#include "oedo/solve/newton.hpp"

namespace oedo {
namespace {

struct Column {
  Model model;
  State state;
  double pressure = 0.0;
};

/// Three spheres stacked on the axis x = y = 1.5 of a 3 x 3 cell, walls touching the ends.
Column column(double lateral_offset) {
  Scene scene;
  scene.bonds.mode = BondMode::none;
  scene.loading.model = LoadingModel::piston;
  Column c;
  c.model = Model::from_scene(scene);
  c.pressure = 0.05 * c.model.P_o;
  State& s = c.state;
  s.box.length = Eigen::Vector3d(3.0, 3.0, 0.0);
  const double a = c.model.a;
  for (int i = 0; i < 3; ++i) s.position.emplace_back(1.5, 1.5, a + 2.0 * a * i);
  s.position[1].x() += lateral_offset;
  s.orientation.assign(3, Eigen::Quaterniond::Identity());
  s.aggregate.assign(3, 0);
  s.bonds = BondList(3, 0);
  s.has_walls = true;
  s.walls = {0.0, 6.0 * a};
  return c;
}

/// After the descent the three spheres share one layer between the walls.
void expect_single_layer(const Column& c, const MinimizeSummary& r) {
  EXPECT_EQ(r.termination, Termination::converged) << r.message;
  EXPECT_LE(r.residual.relative, 1e-10);
  EXPECT_TRUE(r.certified) << r.message;
  EXPECT_EQ(r.negative_modes, 0);
  EXPECT_LT(c.state.walls.height(), 2.0 * c.model.a);
  EXPECT_GT(c.state.walls.height(), 2.0 * c.model.a - c.model.delta_max);
}

TEST(NewtonSaddle, LeavesAColumnStartedNextToTheSaddle) {
  Column c = column(1e-4);
  const DofMap dofs = DofMap::build(c.state, c.model);
  NewtonStatistics stats;
  const MinimizeSummary r = minimize_newton(c.state, dofs, Enthalpy(c.model, c.pressure), NewtonOptions{}, &stats);
  expect_single_layer(c, r);
  std::printf("[ newton ] column near saddle: %d iterations, %d escapes, %d factorizations (%d not PD), %.2g s\n",
              r.iterations, stats.saddle_escapes, stats.factorizations, stats.not_positive_definite, r.seconds);
}

TEST(NewtonSaddle, EscapesAColumnStartedExactlyOnTheSaddle) {
  Column c = column(0.0);
  const DofMap dofs = DofMap::build(c.state, c.model);
  NewtonStatistics stats;
  const MinimizeSummary r = minimize_newton(c.state, dofs, Enthalpy(c.model, c.pressure), NewtonOptions{}, &stats);
  expect_single_layer(c, r);
  // By symmetry the lateral forces vanish exactly: only the certification can see the saddle.
  EXPECT_GE(stats.saddle_escapes, 1);
  std::printf("[ newton ] column on saddle: %d iterations, %d escapes, %.2g s\n", r.iterations, stats.saddle_escapes,
              r.seconds);
}

TEST(NewtonSaddle, ReportsTheSaddleWhenNotAllowedToLeave) {
  Column c = column(0.0);
  const DofMap dofs = DofMap::build(c.state, c.model);
  NewtonOptions options;
  options.max_saddle_escapes = 0;
  const MinimizeSummary r = minimize_newton(c.state, dofs, Enthalpy(c.model, c.pressure), options);
  EXPECT_EQ(r.termination, Termination::converged) << r.message;
  EXPECT_FALSE(r.certified) << r.message;
  // Per lateral axis the column's Hessian is -F/r times the chain Laplacian of three spheres
  // (eigenvalues 0, -F/r, -3F/r): with the rigid translation pinned, two negative modes per axis.
  EXPECT_EQ(r.negative_modes, 4) << r.message;
  EXPECT_NE(r.message.find("saddle"), std::string::npos) << r.message;
  EXPECT_NEAR(c.state.position[1].x(), 1.5, 1e-12);

  // The same count from a dense eigendecomposition of the reduced Hessian.
  const Evaluation ev = Enthalpy(c.model, c.pressure).evaluate(c.state, dofs, Need::hessian);
  Eigen::MatrixXd h = Eigen::MatrixXd(ev.hessian(dofs.size));
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(h);
  int negative = 0;
  for (int k = 0; k < dofs.size; ++k) negative += eig.eigenvalues()[k] < -1e-9 * h.diagonal().maxCoeff();
  EXPECT_EQ(negative, 4);
}

// Without the zero-mode count (a compaction's passes) Newton certifies on its own factorization and
// leaves anything but "no negative eigenvalue" to hessian_inertia: the same verdicts either way.
TEST(NewtonSaddle, CertificationWithoutTheZeroModeCountGivesTheSameVerdicts) {
  for (const bool count : {true, false}) {
    SCOPED_TRACE(count ? "zero modes counted" : "zero modes not counted");
    NewtonOptions options;
    options.count_zero_modes = count;
    Column near = column(1e-4);
    const DofMap near_dofs = DofMap::build(near.state, near.model);
    expect_single_layer(near, minimize_newton(near.state, near_dofs, Enthalpy(near.model, near.pressure), options));

    options.max_saddle_escapes = 0;
    Column on = column(0.0);
    const DofMap on_dofs = DofMap::build(on.state, on.model);
    const MinimizeSummary r = minimize_newton(on.state, on_dofs, Enthalpy(on.model, on.pressure), options);
    EXPECT_FALSE(r.certified) << r.message;
    EXPECT_EQ(r.negative_modes, 4) << r.message;
  }
}

Eigen::SparseMatrix<double> sparse(const Eigen::MatrixXd& m) { return m.sparseView(); }

/// Symmetric 4 x 4 with exactly one eigenvalue below -0.1 and the others above 0.1.
Eigen::MatrixXd one_negative_eigenvalue() {
  Eigen::MatrixXd m(4, 4);
  m << 4, 1, 0, 0,  //
      1, 2, 1.9, 0,  //
      0, 1.9, 1, 0,  //
      0, 0, 0, 3;
  return m;
}

/// Positive semidefinite 5 x 5: a free chain translation (Laplacian of three dofs, eigenvalue 0 along
/// (1,1,1)), a rattler (zero row) and a stiff dof.
Eigen::MatrixXd chain_rattler_and_stiff_dof() {
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(5, 5);
  m.block<3, 3>(0, 0) << 1, -1, 0, -1, 2, -1, 0, -1, 1;
  m(4, 4) = 1e6;
  return m;
}

TEST(NewtonInertia, CountsANegativeEigenvalueAndReturnsItsDirection) {
  const Eigen::MatrixXd m = one_negative_eigenvalue();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(m);
  ASSERT_LT(eig.eigenvalues()[0], -0.1);
  ASSERT_GT(eig.eigenvalues()[1], 0.1);
  Eigen::VectorXd v;
  const Inertia in = hessian_inertia(sparse(m), 1e-9, {}, 1e-4, &v);
  ASSERT_TRUE(in.ok) << in.message;
  EXPECT_EQ(in.negative, 1);
  EXPECT_EQ(in.near_zero, 0);
  EXPECT_EQ(in.positive, 3);
  ASSERT_EQ(v.size(), 4);
  EXPECT_LT(v.dot(m * v), 0.0);
}

TEST(NewtonInertia, PositiveDefiniteMatrixIsCertified) {
  Eigen::MatrixXd m(3, 3);
  m << 2, -1, 0, -1, 2, -1, 0, -1, 2;
  const Inertia in = hessian_inertia(sparse(m), 1e-9);
  ASSERT_TRUE(in.ok) << in.message;
  EXPECT_EQ(in.negative, 0);
  EXPECT_EQ(in.near_zero, 0);
  EXPECT_EQ(in.positive, 3);
}

TEST(NewtonInertia, NegativeOnlyCountAgreesWithTheFullOneAndSkipsTheRest) {
  // Indefinite: the LL' fails, the LDL' counts and points along the negative mode as before.
  const Eigen::MatrixXd m = one_negative_eigenvalue();
  Eigen::VectorXd v;
  Inertia in = hessian_inertia(sparse(m), 1e-9, {}, 1e-4, &v, InertiaCount::negative);
  ASSERT_TRUE(in.ok) << in.message;
  EXPECT_EQ(in.negative, 1);
  EXPECT_EQ(in.near_zero, -1);
  EXPECT_EQ(in.positive, -1);
  ASSERT_EQ(v.size(), 4);
  EXPECT_LT(v.dot(m * v), 0.0);
  // Semidefinite (a free chain translation, a rattler): no negative mode, the zero ones not counted.
  in = hessian_inertia(sparse(chain_rattler_and_stiff_dof()), 1e-9, {}, 1e-4, nullptr, InertiaCount::negative);
  ASSERT_TRUE(in.ok) << in.message;
  EXPECT_EQ(in.negative, 0);
  EXPECT_EQ(in.near_zero, -1);
  // A negative eigenvalue just below the threshold is still caught (the LL' is of S H S + shift I).
  // The tiny diagonal is scaled by floor * median = 1e-4, so -2e-13 reads as -2e-9.
  Eigen::MatrixXd d = Eigen::MatrixXd::Identity(3, 3);
  d(1, 1) = -2e-13;
  in = hessian_inertia(sparse(d), 1e-9, {}, 1e-4, nullptr, InertiaCount::negative);
  ASSERT_TRUE(in.ok) << in.message;
  EXPECT_EQ(in.negative, 1);
  d(1, 1) = -0.5e-13;
  in = hessian_inertia(sparse(d), 1e-9, {}, 1e-4, nullptr, InertiaCount::negative);
  ASSERT_TRUE(in.ok) << in.message;
  EXPECT_EQ(in.negative, 0);
  in = hessian_inertia(sparse(d), 1e-9);
  ASSERT_TRUE(in.ok) << in.message;
  EXPECT_EQ(in.negative, 0);
  EXPECT_EQ(in.near_zero, 1);
}

TEST(NewtonInertia, AnEigenvalueJustAboveTheThresholdIsNotNearZero) {
  // Either side of +shift: 1.5e-13 and 0.5e-13 read as 1.5e-9 and 0.5e-9 on the Jacobi scale
  // (floor 1e-4 times the median 1). The first is a positive eigenvalue (S H S - shift I is
  // positive definite: the count stops at two LL'), the second a near-zero one (the LDL' counts).
  Eigen::MatrixXd d = Eigen::MatrixXd::Identity(3, 3);
  for (const auto& [value, near_zero] : {std::pair{1.5e-13, 0}, std::pair{0.5e-13, 1}, std::pair{0.0, 1}}) {
    d(1, 1) = value;
    const Inertia in = hessian_inertia(sparse(d), 1e-9);
    ASSERT_TRUE(in.ok) << in.message;
    EXPECT_EQ(in.negative, 0) << value;
    EXPECT_EQ(in.near_zero, near_zero) << value;
    EXPECT_EQ(in.positive, 3 - near_zero) << value;
  }
}

TEST(NewtonInertia, ZeroModesAreCountedApartAndPinnedRowsRemoved) {
  // A free translation (Laplacian of a chain: eigenvalue 0 along (1,1,1)), a rattler (zero row),
  // and a stiff dof; pinning one chain dof removes the translation.
  const Eigen::MatrixXd m = chain_rattler_and_stiff_dof();
  Inertia in = hessian_inertia(sparse(m), 1e-9);
  ASSERT_TRUE(in.ok) << in.message;
  EXPECT_EQ(in.negative, 0);
  EXPECT_EQ(in.near_zero, 2);
  EXPECT_EQ(in.positive, 3);
  in = hessian_inertia(sparse(m), 1e-9, {1, 0, 0, 0, 0});
  ASSERT_TRUE(in.ok) << in.message;
  EXPECT_EQ(in.negative, 0);
  EXPECT_EQ(in.near_zero, 1);
  EXPECT_EQ(in.positive, 3);
}

TEST(NewtonInertia, SoftNegativeModeNextToAStiffDofIsFound) {
  // The threshold is relative to each dof's own stiffness: a barrier-stiff dof elsewhere must not
  // hide a negative curvature of -1e-4 on a dof of unit stiffness.
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(3, 3);
  m(0, 0) = 1e8;
  m.block<2, 2>(1, 1) << 1, 1.0001, 1.0001, 1;
  const Inertia in = hessian_inertia(sparse(m), 1e-9);
  ASSERT_TRUE(in.ok) << in.message;
  EXPECT_EQ(in.negative, 1);
}

TEST(NewtonInertia, RejectsBadInput) {
  Eigen::MatrixXd m = Eigen::MatrixXd::Identity(2, 2);
  EXPECT_FALSE(hessian_inertia(sparse(m), 0.0).ok);
  EXPECT_FALSE(hessian_inertia(sparse(m), 1e-9, {1}).ok);
  m(0, 1) = m(1, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(hessian_inertia(sparse(m), 1e-9).ok);
}

}  // namespace
}  // namespace oedo
