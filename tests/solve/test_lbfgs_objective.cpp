// The L-BFGS objective's chain rule away from the reference: its gradient in the scaled
// variables u against central differences of its value, at a nonzero u that rotates spheres by
// about half a radian, moves the walls and strains the box.
#include <gtest/gtest.h>

#include <random>

#include "oedo/solve/lbfgs.hpp"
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

TEST_P(LbfgsObjectiveChain, GradientMatchesFiniteDifferencesAtNonzeroDisplacement) {
  Scene scene;
  scene.loading.model = GetParam().loading;
  scene.loading.box = GetParam().box;
  const Model m = Model::from_scene(scene);
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const State s = testing::random_cluster(seed, m);
    const DofMap dofs = DofMap::build(s, m);
    ASSERT_GT(dofs.rotating_spheres(), 0);
    const Enthalpy enthalpy(m, 2.0 * m.P_o);
    const double overlap = enthalpy.evaluate(s, dofs, Need::value).max_overlap;
    LbfgsObjective f(s, dofs, enthalpy, 1e-10, lbfgs_stiffness(s, dofs, m, overlap));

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

INSTANTIATE_TEST_SUITE_P(Models, LbfgsObjectiveChain,
                         ::testing::Values(Case{"piston", LoadingModel::piston, BoxMode::fixed},
                                           Case{"slab", LoadingModel::slab, BoxMode::fixed},
                                           Case{"bulk_iso", LoadingModel::bulk, BoxMode::iso},
                                           Case{"bulk_z", LoadingModel::bulk, BoxMode::z}),
                         [](const ::testing::TestParamInfo<Case>& info) { return info.param.name; });

}  // namespace
}  // namespace oedo
