// The round-off floor per dof (src/solve/roundoff_floor.hpp): a pair force is computed from a
// coordinate difference, rounded at the larger coordinate, so both partners of a pair that
// straddles the periodic boundary get the floor of the larger one. Found on the main job's last
// step: its largest residuals sat on spheres a few hundredths from x = 0, whose partners across
// the boundary are a box length away, and Newton's stall there (1.22 times the floor estimated
// from each sphere's own coordinate) was round-off (0.42 times the floor estimated this way).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "oedo/energy/enthalpy.hpp"
#include "oedo/solve/residual.hpp"
#include "solve/roundoff_floor.hpp"

namespace oedo {
namespace {

constexpr double kLx = 10.0;

/// Two frictionless spheres pressed together along x (overlap 0.02), without bonds, between
/// pistons that touch neither; sphere 0 sits at x = x0, sphere 1 one diameter less the overlap
/// further on, wrapped into [0, Lx).
State pair_at(const Model& m, double x0) {
  State s;
  s.box.length = Eigen::Vector3d(kLx, kLx, 0.0);
  const double x1 = std::fmod(x0 + 2.0 * m.a - 0.02, kLx);
  s.position = {Eigen::Vector3d(x0, 3.0, 5.0), Eigen::Vector3d(x1, 3.0, 5.0)};
  s.orientation = {Eigen::Quaterniond::Identity(), Eigen::Quaterniond::Identity()};
  s.aggregate = {0, 1};
  s.bonds = BondList(2, 0);
  s.has_walls = true;
  s.walls = {2.0, 8.0};
  return s;
}

struct Floors {
  double x0 = 0.0, x1 = 0.0, stiffness = 0.0, inverse_scale = 0.0;
};

Floors floors(const Model& m, const State& s) {
  const DofMap dofs = DofMap::build(s, m);
  const double pressure = 1.0 * m.P_o;
  const Evaluation ev = Enthalpy(m, pressure).evaluate(s, dofs, Need::hessian);
  const Eigen::VectorXd f = detail::roundoff_floor(s, dofs, ev, m, pressure, 32.0);
  Floors out;
  out.x0 = f[dofs.translation[0]];
  out.x1 = f[dofs.translation[1]];
  for (const auto& t : ev.triplets)
    if (t.row() == dofs.translation[0] && t.col() == dofs.translation[0]) out.stiffness += std::abs(t.value());
  out.inverse_scale =
      relative_gradient(Eigen::VectorXd::Ones(dofs.size), dofs, residual_scales(s, m, pressure))[dofs.translation[0]];
  return out;
}

TEST(RoundoffFloorEstimate, BothPartnersOfAPairAcrossThePeriodicBoundaryGetTheLargerCoordinatesFloor) {
  const Model m = Model::from_scene(Scene{});
  const State across = pair_at(m, kLx - 0.5);  // sphere 1 wraps to x = 0.48
  ASSERT_LT(across.position[1].x(), 1.0);
  const Floors f = floors(m, across);
  ASSERT_GT(f.stiffness, 0.0) << "the spheres do not touch: the test says nothing";
  EXPECT_DOUBLE_EQ(f.x0, f.x1);
  const double expected =
      32.0 * std::numeric_limits<double>::epsilon() * (2.0 * m.a + across.position[0].x()) * f.stiffness * f.inverse_scale;
  EXPECT_NEAR(f.x0, expected, 1e-12 * expected);
}

TEST(RoundoffFloorEstimate, APairAwayFromTheBoundaryTakesItsOwnLargerCoordinate) {
  const Model m = Model::from_scene(Scene{});
  const State inside = pair_at(m, 4.0);
  const Floors f = floors(m, inside);
  ASSERT_GT(f.stiffness, 0.0);
  EXPECT_DOUBLE_EQ(f.x0, f.x1);
  const double expected =
      32.0 * std::numeric_limits<double>::epsilon() * (2.0 * m.a + inside.position[1].x()) * f.stiffness * f.inverse_scale;
  EXPECT_NEAR(f.x0, expected, 1e-12 * expected);
  // and far below the floor of the same pair where it straddles the boundary at x ~ 10
  EXPECT_LT(f.x0, 0.6 * floors(m, pair_at(m, kLx - 0.5)).x0);
}

// The measured rounding (measured_gradient_noise): a rigid shift of every sphere and wall leaves a
// laterally periodic scene's forces exactly as they were, so what it changes is rounding, many
// orders below the forces; and it does change them (otherwise the measurement says nothing). The
// pair here presses into the bottom piston too, so a shift that left a wall behind would change
// the forces by the wall's stiffness times the shift.
TEST(MeasuredGradientNoise, RigidShiftsChangeTheForcesByRoundingAlone) {
  const Model m = Model::from_scene(Scene{});
  State s = pair_at(m, kLx - 0.5);
  // Coordinates with full mantissas (round ones can survive a shift exactly) and a pair axis off x.
  s.position[0] += Eigen::Vector3d(0.0123456789, 0.1415926535, 0.2718281828);
  s.position[1] += Eigen::Vector3d(0.0098765432, 0.1732050807, 0.2236067977);
  // The lower sphere presses into it (both did once, the other past the hard limit: an infeasible
  // state, whose gradient the measurement now skips).
  s.walls.bottom = std::min(s.position[0].z(), s.position[1].z()) - m.a + 0.01;
  const DofMap dofs = DofMap::build(s, m);
  const Enthalpy enthalpy(m, 1.0 * m.P_o);
  const Evaluation ev = enthalpy.evaluate(s, dofs, Need::gradient);
  ASSERT_TRUE(ev.feasible);
  const Eigen::VectorXd g = relative_gradient(ev.gradient, dofs, residual_scales(s, m, enthalpy.pressure()));
  ASSERT_GT(std::abs(g[dofs.translation[1] + 2]), 0.1) << "the sphere does not press into the piston";
  const Eigen::VectorXd noise = detail::measured_gradient_noise(s, dofs, ev, enthalpy, 8);
  ASSERT_EQ(noise.size(), dofs.size);
  EXPECT_GT(noise.maxCoeff(), 0.0);
  EXPECT_LT(noise.maxCoeff(), 1e-12 * g.cwiseAbs().maxCoeff());
}

TEST(MeasuredGradientNoise, NothingIsMeasuredWithoutSidewaysPeriodicity) {
  const Model m = Model::from_scene(Scene{});
  State s = pair_at(m, 4.0);
  s.box.length = Eigen::Vector3d::Zero();
  const DofMap dofs = DofMap::build(s, m);
  const Enthalpy enthalpy(m, 1.0 * m.P_o);
  EXPECT_EQ(detail::measured_gradient_noise(s, dofs, enthalpy.evaluate(s, dofs, Need::gradient), enthalpy, 8).size(), 0);
}

}  // namespace
}  // namespace oedo
