#pragma once
// For the tests of the factorization's plumbing: a sparse positive definite matrix wide enough for
// CHOLMOD's supernodal factorization, and that factorization as Newton runs it (an UpperBlockMatrix
// with one group per dof, analysed once, filled with a diagonal shift, factorized, solved).
#include <gtest/gtest.h>

#include <Eigen/SparseCore>
#include <vector>

#include "solve/cholmod_wrap.hpp"

namespace oedo::testing {

/// The 3D Laplacian of an n^3 grid plus 7 I (and a small varying diagonal, so that no two columns
/// are alike), its upper triangle.
inline Eigen::SparseMatrix<double> grid_laplacian_upper(int n) {
  const int size = n * n * n;
  std::vector<Eigen::Triplet<double>> t;
  auto index = [n](int x, int y, int z) { return (z * n + y) * n + x; };
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const int i = index(x, y, z);
        t.emplace_back(i, i, 7.0 + 1e-3 * (i % 17));
        if (x + 1 < n) t.emplace_back(i, index(x + 1, y, z), -1.0);
        if (y + 1 < n) t.emplace_back(i, index(x, y + 1, z), -1.0);
        if (z + 1 < n) t.emplace_back(i, index(x, y, z + 1), -1.0);
      }
  Eigen::SparseMatrix<double> h(size, size);
  h.setFromTriplets(t.begin(), t.end());
  return h;
}

/// A supernodal LL' of h + shift I, analysed at construction (METIS orders it: its random numbers
/// are one state per process, so analyses may not run on two threads at once). `factor` is open to
/// the test (its switches, its values).
struct SupernodalFactorization {
  explicit SupernodalFactorization(const Eigen::SparseMatrix<double>& h)
      : h(h), matrix(common.get()), factor(common.get()) {
    std::vector<int> group(h.rows());
    for (int d = 0; d < h.rows(); ++d) group[d] = d;
    matrix.update_pattern(h, group);
    fill(0.0);
    EXPECT_TRUE(factor.analyze(matrix.get()));
    EXPECT_TRUE(factor.get()->is_super) << "the test needs CHOLMOD's supernodal factorization";
  }
  void fill(double shift) {
    matrix.fill(h, Eigen::VectorXd(), std::vector<char>(h.rows(), 0), Eigen::VectorXd::Constant(h.rows(), shift));
  }
  detail::FactorStatus factorize(double shift) {
    fill(shift);
    return factor.factorize(matrix.get());
  }
  /// x = (h + shift I)^-1 b for the last factorization, b = LinSpaced(-1, 2).
  Eigen::VectorXd solve() { return factor.solve(rhs()); }
  Eigen::VectorXd rhs() const { return Eigen::VectorXd::LinSpaced(h.rows(), -1.0, 2.0); }

  const Eigen::SparseMatrix<double>& h;
  detail::CholmodCommon common{true};
  detail::UpperBlockMatrix matrix;
  detail::CholmodFactor factor;
};

}  // namespace oedo::testing
