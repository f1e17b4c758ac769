// Enthalpy::evaluate for a value alone (a trial step) runs the core and wall terms first and stops
// past the hard limit; a feasible value has the same parts, bit for bit, as an evaluation with
// derivatives, whose terms keep their order.
#include <gtest/gtest.h>

#include <cmath>

#include "oedo/energy/dof_map.hpp"
#include "oedo/energy/enthalpy.hpp"
#include "support/small_sediment.hpp"

namespace oedo {
namespace {

void expect_same_bits(const EnergyParts& a, const EnergyParts& b) {
  EXPECT_EQ(a.bonds, b.bonds);
  EXPECT_EQ(a.core, b.core);
  EXPECT_EQ(a.walls, b.walls);
  EXPECT_EQ(a.load, b.load);
}

TEST(EnthalpyValue, AFeasibleValueHasTheBitsOfAnEvaluationWithDerivatives) {
  const testing::SmallSediment s = testing::small_sediment();
  const DofMap dofs = DofMap::build(s.state, s.model);
  const Enthalpy enthalpy(s.model, 0.1);
  const Evaluation value = enthalpy.evaluate(s.state, dofs, Need::value);
  ASSERT_TRUE(value.feasible);
  ASSERT_GT(value.energy.bonds, 0.0);
  for (const Need need : {Need::gradient, Need::hessian}) {
    const Evaluation full = enthalpy.evaluate(s.state, dofs, need);
    ASSERT_TRUE(full.feasible);
    expect_same_bits(value.energy, full.energy);
    EXPECT_EQ(value.max_overlap, full.max_overlap);
    EXPECT_EQ(value.contacts, full.contacts);
  }
}

TEST(EnthalpyValue, PastTheHardLimitAValueStopsAfterTheCoreAndWallTerms) {
  testing::SmallSediment s = testing::small_sediment();
  // Sphere 1 pressed into sphere 0, past the hard limit.
  s.state.position[1] = s.state.position[0] + Eigen::Vector3d(2.0 * s.model.a - 1.5 * s.model.delta_max, 0.0, 0.0);
  const DofMap dofs = DofMap::build(s.state, s.model);
  const Enthalpy enthalpy(s.model, 0.1);
  const Evaluation value = enthalpy.evaluate(s.state, dofs, Need::value);
  EXPECT_FALSE(value.feasible);
  EXPECT_GT(value.max_overlap, s.model.delta_max);
  EXPECT_TRUE(std::isinf(value.energy.core));
  EXPECT_EQ(value.energy.bonds, 0.0);  // not evaluated
  EXPECT_EQ(value.energy.load, 0.0);
  // With derivatives every term is evaluated, past the limit too.
  const Evaluation full = enthalpy.evaluate(s.state, dofs, Need::gradient);
  EXPECT_FALSE(full.feasible);
  EXPECT_GT(full.energy.bonds, 0.0);
  EXPECT_EQ(value.max_overlap, full.max_overlap);
  EXPECT_EQ(value.contacts, full.contacts);
}

}  // namespace
}  // namespace oedo
