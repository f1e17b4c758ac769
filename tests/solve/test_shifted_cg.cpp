// shifted_cg (src/solve/shifted_cg.hpp), Newton's conjugate-gradient route: on a random sparse
// positive definite system it meets its tolerance and agrees with a dense Cholesky solve; pinned dofs
// stay 0 and drop out of the system; an indefinite matrix is reported as such (from its diagonal
// or from a direction found on the way), as a failed factorization would be; at the iteration cap
// the last iterate still lowers the quadratic model.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>
#include <vector>

#include "solve/shifted_cg.hpp"

namespace oedo::detail {
namespace {

/// Upper triangle of a random sparse symmetric matrix: a chain plus random couplings, its diagonal
/// shifted by `diagonal` beyond what makes it diagonally dominant (so positive definite for
/// diagonal > 0); condition number about 1 + 2 * (row sum) / diagonal.
Eigen::SparseMatrix<double> random_upper(int n, double diagonal, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> value(-1.0, 1.0);
  std::uniform_int_distribution<int> index(0, n - 1);
  Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(n, n);
  auto couple = [&](int i, int j) {
    const double v = value(rng);
    dense(i, j) += v;
    dense(j, i) += v;
  };
  for (int i = 0; i + 1 < n; ++i) couple(i, i + 1);
  for (int k = 0; k < 3 * n; ++k) {
    const int i = index(rng), j = index(rng);
    if (i != j) couple(i, j);
  }
  for (int i = 0; i < n; ++i) dense(i, i) = dense.row(i).cwiseAbs().sum() + diagonal;
  return dense.triangularView<Eigen::Upper>().toDenseMatrix().sparseView();
}

Eigen::MatrixXd full(const Eigen::SparseMatrix<double>& upper) {
  const Eigen::SparseMatrix<double> both = upper.selfadjointView<Eigen::Upper>();
  return Eigen::MatrixXd(both);
}

Eigen::VectorXd random_vector(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = normal(rng);
  return v;
}

TEST(ShiftedCg, SolvesAPositiveDefiniteSystemToItsTolerance) {
  const int n = 200;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const Eigen::SparseMatrix<double> h = random_upper(n, 0.01, seed);
    const Eigen::VectorXd shift = Eigen::VectorXd::Constant(n, 1e-3);
    const Eigen::VectorXd b = random_vector(n, seed + 10);
    const Eigen::MatrixXd a = full(h) + Eigen::MatrixXd(shift.asDiagonal());
    const Eigen::VectorXd exact = a.llt().solve(b);
    for (const double tolerance : {1e-2, 1e-6, 1e-12}) {
      Eigen::VectorXd x;
      const CgOutcome out = shifted_cg(h, shift, std::vector<char>(n, 0), b, tolerance, 10000, x);
      SCOPED_TRACE("seed " + std::to_string(seed) + ", tolerance " + std::to_string(tolerance));
      EXPECT_EQ(out.stop, CgStop::converged);
      EXPECT_GT(out.iterations, 0);
      EXPECT_LE((a * x - b).norm(), tolerance * b.norm());
      // The error in the A-norm is at most cond(A)^(1/2) times the relative residual; here well within 100x.
      EXPECT_LE((x - exact).norm(), 100.0 * tolerance * exact.norm());
    }
  }
}

TEST(ShiftedCg, LooserTolerancesTakeFewerIterations) {
  const int n = 300;
  const Eigen::SparseMatrix<double> h = random_upper(n, 1e-3, 7);
  const Eigen::VectorXd shift = Eigen::VectorXd::Zero(n), b = random_vector(n, 8);
  Eigen::VectorXd x;
  const int loose = shifted_cg(h, shift, std::vector<char>(n, 0), b, 1e-2, 10000, x).iterations;
  const int tight = shifted_cg(h, shift, std::vector<char>(n, 0), b, 1e-10, 10000, x).iterations;
  EXPECT_LT(loose, tight);
}

TEST(ShiftedCg, PinnedDofsStayZeroAndLeaveTheSystem) {
  const int n = 60;
  const Eigen::SparseMatrix<double> h = random_upper(n, 0.1, 4);
  const Eigen::VectorXd shift = Eigen::VectorXd::Constant(n, 0.5);
  Eigen::VectorXd b = random_vector(n, 5);
  std::vector<char> pinned(n, 0);
  std::vector<int> free;
  for (int k = 0; k < n; ++k) {
    pinned[k] = k % 7 == 3;
    if (pinned[k])
      b[k] = 0.0;
    else
      free.push_back(k);
  }
  Eigen::VectorXd x;
  ASSERT_EQ(shifted_cg(h, shift, pinned, b, 1e-13, 10000, x).stop, CgStop::converged);
  const Eigen::MatrixXd a = full(h) + Eigen::MatrixXd(shift.asDiagonal());
  const int m = static_cast<int>(free.size());
  Eigen::MatrixXd reduced(m, m);
  Eigen::VectorXd rb(m);
  for (int i = 0; i < m; ++i) {
    rb[i] = b[free[i]];
    for (int j = 0; j < m; ++j) reduced(i, j) = a(free[i], free[j]);
  }
  const Eigen::VectorXd want = reduced.llt().solve(rb);
  for (int k = 0; k < n; ++k) {
    if (pinned[k]) {
      EXPECT_EQ(x[k], 0.0) << "dof " << k;
    }
  }
  for (int i = 0; i < m; ++i) EXPECT_NEAR(x[free[i]], want[i], 1e-9 * want.norm()) << "dof " << free[i];
}

TEST(ShiftedCg, ThreadsSolveTheSameSystemAndRepeatTheirBits) {
  const int n = 400;
  const Eigen::SparseMatrix<double> h = random_upper(n, 0.01, 13);
  const Eigen::VectorXd shift = Eigen::VectorXd::Constant(n, 1e-3), b = random_vector(n, 14);
  std::vector<char> pinned(n, 0);
  pinned[17] = pinned[200] = 1;
  Eigen::VectorXd rhs = b;
  rhs[17] = rhs[200] = 0.0;
  Eigen::VectorXd one;
  ASSERT_EQ(shifted_cg(h, shift, pinned, rhs, 1e-13, 10000, one, 1).stop, CgStop::converged);
  for (const int threads : {2, 3}) {
    Eigen::VectorXd first, second;
    ASSERT_EQ(shifted_cg(h, shift, pinned, rhs, 1e-13, 10000, first, threads).stop, CgStop::converged);
    shifted_cg(h, shift, pinned, rhs, 1e-13, 10000, second, threads);
    EXPECT_EQ(first, second) << threads << " threads";
    EXPECT_EQ(first[17], 0.0);
    EXPECT_LE((first - one).norm(), 1e-10 * one.norm()) << threads << " threads";
  }
}

TEST(ShiftedCg, ReportsAnIndefiniteMatrixAsAFailedFactorizationWould) {
  const int n = 100;
  const Eigen::SparseMatrix<double> h = random_upper(n, 0.01, 9);
  const Eigen::VectorXd b = random_vector(n, 10);
  Eigen::VectorXd x;
  // A negative diagonal entry: caught before any iteration.
  Eigen::VectorXd shift = Eigen::VectorXd::Zero(n);
  shift[42] = -2.0 * h.coeff(42, 42);
  CgOutcome out = shifted_cg(h, shift, std::vector<char>(n, 0), b, 1e-10, 10000, x);
  EXPECT_EQ(out.stop, CgStop::negative_curvature);
  EXPECT_EQ(out.iterations, 0);
  // Positive diagonal, but indefinite: [[1, 2], [2, 1]] has eigenvalues 3 and -1, so CG meets a
  // direction of negative curvature once it has both components.
  Eigen::SparseMatrix<double> two(2, 2);
  two.insert(0, 0) = 1.0;
  two.insert(0, 1) = 2.0;
  two.insert(1, 1) = 1.0;
  Eigen::VectorXd rhs(2);
  rhs << 1.0, -0.3;
  out = shifted_cg(two, Eigen::VectorXd::Zero(2), std::vector<char>(2, 0), rhs, 1e-12, 100, x);
  EXPECT_EQ(out.stop, CgStop::negative_curvature);
  // The same matrix shifted by 1.5 is positive definite (eigenvalues 4.5 and 0.5).
  out = shifted_cg(two, Eigen::VectorXd::Constant(2, 1.5), std::vector<char>(2, 0), rhs, 1e-12, 100, x);
  EXPECT_EQ(out.stop, CgStop::converged);
}

TEST(ShiftedCg, AtTheIterationCapTheIterateStillLowersTheModel) {
  const int n = 300;
  const Eigen::SparseMatrix<double> h = random_upper(n, 1e-4, 11);
  const Eigen::VectorXd shift = Eigen::VectorXd::Zero(n), b = random_vector(n, 12);
  const Eigen::MatrixXd a = full(h);
  double previous = 0.0;
  for (const int cap : {1, 2, 5, 20}) {
    Eigen::VectorXd x;
    const CgOutcome out = shifted_cg(h, shift, std::vector<char>(n, 0), b, 1e-14, cap, x);
    EXPECT_EQ(out.stop, CgStop::iteration_cap);
    EXPECT_EQ(out.iterations, cap);
    // q(x) = x'Ax/2 - b'x, which Newton's step -x lowers along -g: negative, and falling with the iterations.
    const double model = 0.5 * x.dot(a * x) - b.dot(x);
    EXPECT_LT(model, previous) << "cap " << cap;
    previous = model;
  }
}

}  // namespace
}  // namespace oedo::detail
