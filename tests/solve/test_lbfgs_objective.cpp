// The L-BFGS objective's chain rule away from the reference: its gradient in the scaled
// variables u against central differences of its value, at a nonzero u that rotates spheres by
// about half a radian, moves the walls and strains the box; and the same seen through a Hessian
// preconditioner (LbfgsOptions::precondition_every), whose variables mix every dof.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <limits>
#include <random>

#include "oedo/solve/lbfgs.hpp"
#include "solve/cholmod_wrap.hpp"
#include "solve/hessian_preconditioner.hpp"
#include "support/random_cluster.hpp"

namespace oedo {
namespace {

struct Case {
  std::string name;
  LoadingModel loading;
  BoxMode box;
};
void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

class LbfgsObjectiveChain : public ::testing::TestWithParam<Case> {};

Model model_of(const Case& c) {
  Scene scene;
  scene.loading.model = c.loading;
  scene.loading.box = c.box;
  return Model::from_scene(scene);
}

/// A random cluster at P/P_o = 2 and the objective L-BFGS would see from it (members in the order
/// the objective's references need them).
struct ClusterObjective {
  ClusterObjective(const Model& model, std::uint64_t seed)
      : m(model), s(testing::random_cluster(seed, m)), dofs(DofMap::build(s, m)), enthalpy(m, 2.0 * m.P_o),
        f(s, dofs, enthalpy, 1e-10, lbfgs_stiffness(s, dofs, m, enthalpy.evaluate(s, dofs, Need::value).max_overlap)) {}
  Model m;
  State s;
  DofMap dofs;
  Enthalpy enthalpy;
  LbfgsObjective f;
};

TEST_P(LbfgsObjectiveChain, GradientMatchesFiniteDifferencesAtNonzeroDisplacement) {
  const Model m = model_of(GetParam());
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    ClusterObjective c(m, seed);
    const DofMap& dofs = c.dofs;
    LbfgsObjective& f = c.f;
    ASSERT_GT(dofs.rotating_spheres(), 0);

    // Physical displacement x, then u = x / S.
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> uni(-1.0, 1.0);
    Eigen::VectorXd x(dofs.size);
    for (int k = 0; k < dofs.size; ++k) x[k] = 2e-3 * uni(rng);
    for (int r : dofs.rotation)
      if (r >= 0) x.segment<3>(r) = 0.5 * testing::random_direction(rng);
    if (dofs.box_strain >= 0) x[dofs.box_strain] = 4e-3;
    const Eigen::VectorXd u = x.cwiseQuotient(f.variable_scale());

    const LbfgsObjective::Point p = f.evaluate(u);
    ASSERT_TRUE(p.feasible);
    const double scale = p.gradient.cwiseAbs().maxCoeff();
    ASSERT_GT(scale, 0.0);
    // Steps of 1e-6 in physical units, expressed in u.
    double worst = 0.0;
    for (int k = 0; k < dofs.size; ++k) {
      const double h = 1e-6 / f.variable_scale()[k];
      Eigen::VectorXd up = u, down = u;
      up[k] += h;
      down[k] -= h;
      const LbfgsObjective::Point a = f.evaluate(up), b = f.evaluate(down);
      ASSERT_TRUE(a.feasible && b.feasible);
      const double fd = f.value(a.energy, 0.0) / (2 * h) - f.value(b.energy, 0.0) / (2 * h);
      worst = std::max(worst, std::abs(fd - p.gradient[k]));
    }
    EXPECT_LT(worst, 1e-6 * scale) << GetParam().name << " seed " << seed;
  }
}

// Through the preconditioner u no longer maps to single dofs, so the check is directional: the
// gradient along random directions d against central differences of f(u + h d), over a sweep of h.
TEST_P(LbfgsObjectiveChain, PreconditionedGradientMatchesDirectionalDifferences) {
  const Model m = model_of(GetParam());
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    ClusterObjective c(m, seed);
    const DofMap& dofs = c.dofs;
    LbfgsObjective& f = c.f;
    const Eigen::SparseMatrix<double> h =
        detail::upper_from_triplets(c.enthalpy.evaluate(c.s, dofs, Need::hessian).triplets, dofs.size);
    detail::HessianPreconditioner pre(h, std::sqrt(f.energy_scale()) * f.variable_scale(), dofs.groups(), 1e-6, 1e6);
    ASSERT_TRUE(pre.ok());
    f.precondition(&pre);

    std::mt19937_64 rng(seed);
    std::normal_distribution<double> normal;
    Eigen::VectorXd u(dofs.size), d(dofs.size);
    for (int k = 0; k < dofs.size; ++k) u[k] = normal(rng);
    // A start about 1e-3 from the reference in physical units, rotations included.
    const double reach = f.variable_scale().cwiseProduct(pre.to_v(u)).cwiseAbs().maxCoeff();
    u *= 1e-3 / reach;
    const LbfgsObjective::Point p = f.evaluate(u);
    ASSERT_TRUE(p.feasible);
    for (int trial = 0; trial < 4; ++trial) {
      for (int k = 0; k < dofs.size; ++k) d[k] = normal(rng);
      d /= f.variable_scale().cwiseProduct(pre.to_v(d)).cwiseAbs().maxCoeff();  // |physical step| <= h
      const double slope = p.gradient.dot(d);
      double best = std::numeric_limits<double>::infinity();
      for (double h : {1e-4, 1e-5, 1e-6, 1e-7}) {
        const LbfgsObjective::Point up = f.evaluate(u + h * d), down = f.evaluate(u - h * d);
        ASSERT_TRUE(up.feasible && down.feasible);
        const double fd = (f.value(up.energy, 0.0) - f.value(down.energy, 0.0)) / (2 * h);
        best = std::min(best, std::abs(fd - slope));
      }
      // Relative to |g| |d|, the largest the slope could be: a wrong transform is off by O(1) there.
      EXPECT_LT(best, 1e-6 * p.gradient.norm() * d.norm())
          << GetParam().name << " seed " << seed << " direction " << trial << ": slope " << slope;
    }
  }
}

// At its reference the preconditioned curvature is the identity up to the shift: T' A T = I - mu
// (A + mu I)^-1, so on a positive definite A with a tiny shift every T' A T e_k is e_k; on an
// indefinite A the shift found lies past its lowest eigenvalue.
TEST(HessianPreconditioner, WhitensTheMatrixItFactorizes) {
  const int n = 12;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd b(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) b(i, j) = normal(rng);
  std::vector<int> group(n);
  for (int k = 0; k < n; ++k) group[k] = k / 3;
  for (double lowest : {0.5, -0.3}) {
    Eigen::MatrixXd dense = b * b.transpose() / n;
    const double lambda_min = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(dense).eigenvalues()[0];
    dense += (lowest - lambda_min) * Eigen::MatrixXd::Identity(n, n);
    const Eigen::SparseMatrix<double> a = dense.triangularView<Eigen::Upper>().toDenseMatrix().sparseView();
    detail::HessianPreconditioner pre(a, Eigen::VectorXd(), group, 1e-12, 1e6);
    ASSERT_TRUE(pre.ok());
    if (lowest > 0) {
      EXPECT_EQ(pre.shift(), 1e-12);
      for (int k = 0; k < n; ++k) {
        const Eigen::VectorXd e = Eigen::VectorXd::Unit(n, k);
        const Eigen::VectorXd w = pre.gradient_to_u(dense * pre.to_v(e));
        EXPECT_LT((w - e).cwiseAbs().maxCoeff(), 1e-10) << "column " << k;
      }
    } else {
      EXPECT_GT(pre.shift(), 0.3);
      EXPECT_LE(pre.shift(), 3.0) << "tenfold steps from 1e-12 reach the first shift past 0.3";
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Models, LbfgsObjectiveChain,
                         ::testing::Values(Case{"piston", LoadingModel::piston, BoxMode::fixed},
                                           Case{"slab", LoadingModel::slab, BoxMode::fixed},
                                           Case{"bulk_iso", LoadingModel::bulk, BoxMode::iso},
                                           Case{"bulk_z", LoadingModel::bulk, BoxMode::z}),
                         [](const ::testing::TestParamInfo<Case>& info) { return info.param.name; });

}  // namespace
}  // namespace oedo
