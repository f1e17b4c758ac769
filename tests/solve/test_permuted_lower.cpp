// PermutedLower (src/solve/permuted_lower.hpp) inside CholmodFactor::factorize: the factor from the
// kept tril(P A P') must be CHOLMOD's own bit for bit, the pattern built once per input pattern, and
// the values (UpperBlockMatrix::fill's and the copy's) the same on one and two threads.
#include <gtest/gtest.h>

#include <Eigen/SparseCore>
#include <cstring>
#include <vector>

#include "solve/cholmod_wrap.hpp"
#include "solve/permuted_lower.hpp"
#include "support/supernodal_factorization.hpp"

namespace oedo::detail {
namespace {

struct Factored {
  Eigen::VectorXd x;                 ///< A^-1 b
  std::vector<double> values;        ///< L's numeric values
  int builds = 0;
};

/// Factorizes h + shift I for each shift in turn, by one factor, and returns the last.
Factored factor_with(bool kept, const Eigen::SparseMatrix<double>& h, const std::vector<double>& shifts) {
  testing::SupernodalFactorization f(h);
  f.factor.keep_permuted_lower(kept);
  for (const double shift : shifts) EXPECT_EQ(f.factorize(shift), FactorStatus::ok);
  Factored out;
  out.x = f.solve();
  const cholmod_factor* l = f.factor.get();
  const auto* lx = static_cast<const double*>(l->x);
  out.values.assign(lx, lx + l->xsize);
  out.builds = f.factor.permuted_lower_builds();
  return out;
}

TEST(PermutedLower, FactorsAsCholmodsOwnTransposeBitForBitAndBuildsItsPatternOnce) {
  const Eigen::SparseMatrix<double> h = testing::grid_laplacian_upper(14);
  const std::vector<double> shifts{0.0, 0.5, 1e-3, 2.0};
  const Factored kept = factor_with(true, h, shifts), cholmods = factor_with(false, h, shifts);
  EXPECT_EQ(kept.builds, 1);
  EXPECT_EQ(cholmods.builds, 0);
  ASSERT_EQ(kept.values.size(), cholmods.values.size());
  ASSERT_GT(kept.values.size(), 0u);
  EXPECT_EQ(std::memcmp(kept.values.data(), cholmods.values.data(), sizeof(double) * kept.values.size()), 0);
  ASSERT_EQ(kept.x.size(), cholmods.x.size());
  EXPECT_EQ(std::memcmp(kept.x.data(), cholmods.x.data(), sizeof(double) * kept.x.size()), 0);
  // And the solve applies the permutation: A x = b.
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(h.rows(), -1.0, 2.0);
  const Eigen::VectorXd ax = h.selfadjointView<Eigen::Upper>() * kept.x + 2.0 * kept.x;
  EXPECT_LT((ax - b).norm(), 1e-12 * b.norm());
}

// A new pattern (a new analysis) rebuilds it; a matrix that is not positive definite still fails.
TEST(PermutedLower, RebuildsForANewPatternAndReportsAnIndefiniteMatrix) {
  CholmodCommon common(true);
  CholmodFactor factor(common.get());
  for (const int n : {12, 14}) {
    const Eigen::SparseMatrix<double> h = testing::grid_laplacian_upper(n);
    UpperBlockMatrix matrix(common.get());
    std::vector<int> group(h.rows());
    for (int d = 0; d < h.rows(); ++d) group[d] = d;
    matrix.update_pattern(h, group);
    matrix.fill(h, Eigen::VectorXd(), std::vector<char>(h.rows(), 0), Eigen::VectorXd::Zero(h.rows()));
    ASSERT_TRUE(factor.analyze(matrix.get()));
    EXPECT_EQ(factor.factorize(matrix.get()), FactorStatus::ok);
    matrix.fill(h, Eigen::VectorXd(), std::vector<char>(h.rows(), 0), Eigen::VectorXd::Constant(h.rows(), -20.0));
    EXPECT_EQ(factor.factorize(matrix.get()), FactorStatus::not_positive_definite);
  }
  EXPECT_EQ(factor.permuted_lower_builds(), 2);
}

// Newton fills A and copies it into tril(P A P') on the own factorization's threads: the values
// must be the one-thread values bit for bit, pinned dofs included (1 on the diagonal, 0 elsewhere).
TEST(PermutedLower, FillsAndCopiesTheSameValuesOnTwoThreads) {
  const Eigen::SparseMatrix<double> h = testing::grid_laplacian_upper(10);
  const int n = static_cast<int>(h.rows());
  CholmodCommon common(true);
  UpperBlockMatrix matrix(common.get());
  std::vector<int> group(n);
  for (int d = 0; d < n; ++d) group[d] = d;
  matrix.update_pattern(h, group);
  std::vector<char> pinned(n, 0);
  for (int d = 0; d < n; d += 7) pinned[d] = 1;
  const Eigen::VectorXd scale = Eigen::VectorXd::LinSpaced(n, 0.5, 2.0);
  const Eigen::VectorXd shift = Eigen::VectorXd::LinSpaced(n, 1e-3, 1.0);
  std::vector<int> perm(n);
  for (int d = 0; d < n; ++d) perm[d] = (d * 37) % n;  // 37 and 1000 are coprime: a permutation
  auto values = [](const cholmod_sparse* a) {
    const auto* x = static_cast<const double*>(a->x);
    const auto* p = static_cast<const int*>(a->p);
    return std::vector<double>(x, x + p[a->ncol]);
  };
  std::vector<double> filled[2], copied[2];
  for (const int threads : {1, 2}) {
    matrix.set_threads(threads);
    matrix.fill(h, scale, pinned, shift);
    filled[threads - 1] = values(matrix.get());
    PermutedLower lower(common.get());
    copied[threads - 1] = values(lower.of(matrix.get(), perm.data(), threads));
  }
  ASSERT_EQ(filled[0].size(), filled[1].size());
  EXPECT_EQ(std::memcmp(filled[0].data(), filled[1].data(), sizeof(double) * filled[0].size()), 0);
  ASSERT_EQ(copied[0].size(), copied[1].size());
  EXPECT_EQ(std::memcmp(copied[0].data(), copied[1].data(), sizeof(double) * copied[0].size()), 0);
  const cholmod_sparse* a = matrix.get();
  const auto* ap = static_cast<const int*>(a->p);
  const auto* ai = static_cast<const int*>(a->i);
  for (int c = 0; c < n; c += 7)
    for (int k = ap[c]; k < ap[c + 1]; ++k) EXPECT_EQ(filled[1][k], ai[k] == c ? 1.0 : 0.0) << "pinned column " << c;
  EXPECT_EQ(filled[1][ap[2] - 1], scale[1] * scale[1] * h.coeff(1, 1) + shift[1]);
}

}  // namespace
}  // namespace oedo::detail
