// Every energy term's gradient and Hessian against central finite differences at random
// configurations: translations, rotations, piston walls, the bulk box strain, across periodic faces.
#include <gtest/gtest.h>

#include <string>

#include "oedo/energy/enthalpy.hpp"
#include "oedo/energy/terms.hpp"
#include "support/finite_difference.hpp"
#include "support/random_cluster.hpp"

namespace oedo {
namespace {

using testing::EnergyFunction;

struct Case {
  std::string name;
  LoadingModel loading;
  BoxMode box;
  std::string term;  // bond, core, wall, load, enthalpy
};
void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

Model model_for(const Case& c) {
  Scene scene;
  scene.loading.model = c.loading;
  scene.loading.box = c.box;
  Model m = Model::from_scene(scene);
  return m;
}

EnergyFunction function_for(const Case& c, const Model& m, const DofMap& dofs) {
  const double pressure = 3.0 * m.P_o;
  if (c.term == "bond") return [=](const State& s, Assembly& a) { return add_bond_energy(s, dofs, m, a); };
  if (c.term == "core") return [=](const State& s, Assembly& a) { return add_core_energy(s, dofs, m, a).energy; };
  if (c.term == "wall") return [=](const State& s, Assembly& a) { return add_wall_energy(s, dofs, m, a).energy; };
  if (c.term == "load")
    return [=](const State& s, Assembly& a) { return add_load_energy(s, dofs, m, pressure, a); };
  return [=](const State& s, Assembly& a) {
    Evaluation ev = Enthalpy(m, pressure).evaluate(s, dofs, a.need);
    if (a.need != Need::value) a.gradient = ev.gradient;
    a.triplets = ev.triplets;
    return ev.energy.total();
  };
}

class Derivatives : public ::testing::TestWithParam<Case> {};

// Steps small enough never to push an overlap past the hard limit (margin 0.01).
const std::vector<double> kSteps{1e-3, 1e-4, 1e-5, 1e-6};

void expect_converges(const testing::SweepResult& r, const std::string& what) {
  ASSERT_GT(r.scale, 1e-3) << what << ": analytic value is zero, the check would be vacuous";
  EXPECT_LT(r.best(), 1e-6 * std::max(1.0, r.scale)) << what;
  // Central differences: error ~ h^2 until round-off; from 1e-3 to 1e-4 it must drop ~100x.
  if (r.error[0] > 1e-7 * r.scale) {
    EXPECT_LT(r.error[1], 0.05 * r.error[0]) << what << ": not O(h^2)";
  }
}

TEST_P(Derivatives, GradientMatchesFiniteDifferences) {
  const Case& c = GetParam();
  const Model m = model_for(c);
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const State s = testing::random_cluster(seed, m);
    const DofMap dofs = DofMap::build(s, m);
    expect_converges(testing::sweep_gradient(function_for(c, m, dofs), s, dofs, kSteps),
                     c.name + " seed " + std::to_string(seed));
  }
}

TEST_P(Derivatives, HessianMatchesFiniteDifferencesOfGradient) {
  const Case& c = GetParam();
  if (c.term == "load" && c.loading != LoadingModel::bulk) GTEST_SKIP() << "linear term, Hessian is zero";
  const Model m = model_for(c);
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const State s = testing::random_cluster(seed, m);
    const DofMap dofs = DofMap::build(s, m);
    expect_converges(testing::sweep_hessian(function_for(c, m, dofs), s, dofs, kSteps),
                     c.name + " seed " + std::to_string(seed));
  }
}

TEST_P(Derivatives, HessianIsSymmetric) {
  const Case& c = GetParam();
  const Model m = model_for(c);
  const State s = testing::random_cluster(7, m);
  const DofMap dofs = DofMap::build(s, m);
  const Eigen::MatrixXd h = testing::evaluate(function_for(c, m, dofs), s, dofs, Need::hessian).hessian;
  EXPECT_LE((h - h.transpose()).cwiseAbs().maxCoeff(), 1e-12 * std::max(1.0, h.cwiseAbs().maxCoeff()));
}

INSTANTIATE_TEST_SUITE_P(
    Terms, Derivatives,
    ::testing::Values(Case{"bond_piston", LoadingModel::piston, BoxMode::fixed, "bond"},
                      Case{"bond_bulk_iso", LoadingModel::bulk, BoxMode::iso, "bond"},
                      Case{"bond_bulk_z", LoadingModel::bulk, BoxMode::z, "bond"},
                      Case{"core_piston", LoadingModel::piston, BoxMode::fixed, "core"},
                      Case{"core_bulk_iso", LoadingModel::bulk, BoxMode::iso, "core"},
                      Case{"core_bulk_z", LoadingModel::bulk, BoxMode::z, "core"},
                      Case{"wall_piston", LoadingModel::piston, BoxMode::fixed, "wall"},
                      Case{"load_piston", LoadingModel::piston, BoxMode::fixed, "load"},
                      Case{"load_slab", LoadingModel::slab, BoxMode::fixed, "load"},
                      Case{"load_bulk_iso", LoadingModel::bulk, BoxMode::iso, "load"},
                      Case{"load_bulk_z", LoadingModel::bulk, BoxMode::z, "load"},
                      Case{"enthalpy_piston", LoadingModel::piston, BoxMode::fixed, "enthalpy"},
                      Case{"enthalpy_slab", LoadingModel::slab, BoxMode::fixed, "enthalpy"},
                      Case{"enthalpy_bulk_iso", LoadingModel::bulk, BoxMode::iso, "enthalpy"},
                      Case{"enthalpy_bulk_z", LoadingModel::bulk, BoxMode::z, "enthalpy"}),
    [](const ::testing::TestParamInfo<Case>& info) { return info.param.name; });

}  // namespace
}  // namespace oedo
