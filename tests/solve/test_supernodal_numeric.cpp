// oedo's own supernodal numeric factorization (solve/supernodal_numeric.hpp) on CHOLMOD's analysis:
// the factor CHOLMOD's solves use must be CHOLMOD's own up to rounding, the same bits on one, two and
// three threads however its supernodes are split into panels, and an indefinite matrix refused as
// CHOLMOD refuses it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "support/supernodal_factorization.hpp"

namespace oedo {
namespace {

std::vector<double> factor_values(const cholmod_factor* L) {
  const double* x = static_cast<const double*>(L->x);
  return std::vector<double>(x, x + L->xsize);
}

int widest_supernode(const cholmod_factor* L) {
  const int* super = static_cast<const int*>(L->super);
  int widest = 0;
  for (std::size_t s = 0; s < L->nsuper; ++s) widest = std::max(widest, super[s + 1] - super[s]);
  return widest;
}

// The Laplacian's smallest eigenvalue is 7 - 6 cos(pi / (n + 1)) > 1 + a bit: shifts from -0.9 on
// are positive definite, -20 is not. Panels of 4 columns split most supernodes into many, the
// default width the widest ones into a few.
class SupernodalNumericPanels : public ::testing::TestWithParam<int> {};

TEST_P(SupernodalNumericPanels, FactorsAsCholmodDoesToRoundingAndTheSameBitsOnTwoAndThreeThreads) {
  const int width = GetParam();
  const Eigen::SparseMatrix<double> h = testing::grid_laplacian_upper(12);
  testing::SupernodalFactorization f(h);
  f.factor.set_panel_width(width);
  ASSERT_GT(f.factor.get()->nsuper, 8) << "the test needs a tree of supernodes";
  ASSERT_GE(widest_supernode(f.factor.get()), 2 * width) << "the test needs a supernode split into panels";
  for (double shift : {0.0, 1e-3, -0.9, 5.0}) {
    f.factor.use_own_numeric(0);
    ASSERT_EQ(f.factorize(shift), detail::FactorStatus::ok);
    const std::vector<double> cholmod = factor_values(f.factor.get());
    const Eigen::VectorXd x_cholmod = f.solve();

    f.factor.use_own_numeric(1);
    ASSERT_EQ(f.factorize(shift), detail::FactorStatus::ok);
    const std::vector<double> one = factor_values(f.factor.get());
    const Eigen::VectorXd x_one = f.solve();
    ASSERT_EQ(one.size(), cholmod.size());
    double scale = 0.0, worst = 0.0;
    for (std::size_t k = 0; k < one.size(); ++k) {
      scale = std::max(scale, std::abs(cholmod[k]));
      worst = std::max(worst, std::abs(one[k] - cholmod[k]));
    }
    EXPECT_LE(worst, 1e-13 * scale) << "shift " << shift;
    // The solution through CHOLMOD's solves, checked against h itself.
    const Eigen::VectorXd residual = h.selfadjointView<Eigen::Upper>() * x_one + shift * x_one - f.rhs();
    EXPECT_LE(residual.norm(), 1e-12 * f.rhs().norm()) << "shift " << shift;
    EXPECT_LE((x_one - x_cholmod).norm(), 1e-12 * x_cholmod.norm()) << "shift " << shift;

    for (int threads : {2, 3}) {
      f.factor.use_own_numeric(threads);
      for (int repeat = 0; repeat < 5; ++repeat) {  // whatever order the threads take the panels in
        ASSERT_EQ(f.factorize(shift), detail::FactorStatus::ok);
        const std::vector<double> many = factor_values(f.factor.get());
        EXPECT_EQ(std::memcmp(many.data(), one.data(), sizeof(double) * one.size()), 0)
            << "shift " << shift << ", " << threads << " threads";
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Widths, SupernodalNumericPanels,
                         ::testing::Values(4, detail::SupernodalNumeric::default_panel_width));

TEST(SupernodalNumeric, RefusesAnIndefiniteMatrixOnOneAndTwoThreadsAndFactorsAfterIt) {
  const Eigen::SparseMatrix<double> h = testing::grid_laplacian_upper(10);
  testing::SupernodalFactorization f(h);
  f.factor.set_panel_width(4);  // the refused column inside a split supernode, too
  for (int threads : {0, 1, 2}) {
    f.factor.use_own_numeric(threads);
    EXPECT_EQ(f.factorize(-20.0), detail::FactorStatus::not_positive_definite) << threads << " threads";
    EXPECT_LT(f.factor.get()->minor, f.factor.get()->n);
    ASSERT_EQ(f.factorize(0.5), detail::FactorStatus::ok) << threads << " threads";
    const Eigen::VectorXd x = f.solve();
    const Eigen::VectorXd residual = h.selfadjointView<Eigen::Upper>() * x + 0.5 * x - f.rhs();
    EXPECT_LE(residual.norm(), 1e-12 * f.rhs().norm()) << threads << " threads";
  }
}

}  // namespace
}  // namespace oedo
