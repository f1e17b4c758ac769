// The triangular column of the paper's Fig. 4 (permanent bonds, between the pistons). The paper
// sees it twist under small loads, then buckle. oedo's explicit stepper with the paper's stop rule
// (moves below a/100 for 20 steps) reproduces that sequence; Newton, run to a relative residual of
// 1e-10, finds that the straight column is no equilibrium at all: with l_a = l_o every bond starts
// compressed, and the bundles relax by twisting and tilting even at P/P_o = 1e-10
// (studies/column/ has the numbers and pictures). Both facts are asserted here, with thresholds
// set between the measured values (seed 1) and the opposite behaviour.
#include <gtest/gtest.h>
#include <fmt/format.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "oedo/build/initial_state.hpp"
#include "oedo/run/equilibrate.hpp"
#include "oedo/run/pressure_protocol.hpp"
#include "oedo/scene/scene_io.hpp"

namespace oedo {
namespace {

constexpr double kDegree = std::numbers::pi / 180.0;

/// The shape of a column of layers of three spheres (spheres 3l, 3l+1, 3l+2 form layer l).
struct ColumnShape {
  double height = 0.0;           ///< wall to wall [2a]
  double largest_layer_twist = 0.0;  ///< |relative in-plane rotation| of two neighbouring layers [rad]
  double tilt = 0.0;             ///< lateral offset of the top layer's centroid from the bottom one's
  double bend = 0.0;             ///< largest distance of a layer centroid from the bottom-top line
};

ColumnShape shape(const State& start, const State& s) {
  const int layers = s.size() / 3;
  std::vector<double> angle(layers);
  std::vector<Eigen::Vector3d> centroid(layers);
  for (int l = 0; l < layers; ++l) {
    Eigen::Vector3d c0 = Eigen::Vector3d::Zero(), c = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) {
      c0 += start.position[3 * l + k] / 3.0;
      c += s.position[3 * l + k] / 3.0;
    }
    // The in-plane rotation that best maps the layer's start triangle onto the current one.
    double cross = 0.0, dot = 0.0;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d r0 = start.position[3 * l + k] - c0, r = s.position[3 * l + k] - c;
      cross += r0.x() * r.y() - r0.y() * r.x();
      dot += r0.x() * r.x() + r0.y() * r.y();
    }
    angle[l] = std::atan2(cross, dot);
    centroid[l] = c;
  }
  ColumnShape out;
  out.height = s.walls.top - s.walls.bottom;
  const Eigen::Vector3d bottom = centroid.front(), axis = centroid.back() - bottom;
  out.tilt = axis.head<2>().norm();
  for (int l = 0; l < layers; ++l) {
    if (l > 0) {
      const double d = std::remainder(angle[l] - angle[l - 1], 2.0 * std::numbers::pi);
      out.largest_layer_twist = std::max(out.largest_layer_twist, std::abs(d));
    }
    const double t = (centroid[l].z() - bottom.z()) / axis.z();
    out.bend = std::max(out.bend, (centroid[l].head<2>() - (bottom + t * axis).head<2>()).norm());
  }
  return out;
}

Scene column_scene(const std::vector<std::string>& extra) {
  std::vector<std::string> overrides = {"initial.kind=column", "initial.column_layers=6", "bonds.mode=permanent",
                                        "box.Lx=3.5", "box.Ly=3.5"};
  overrides.insert(overrides.end(), extra.begin(), extra.end());
  return load_scene(std::nullopt, overrides);
}

// Measured (seed 1, P/P_o = 1e-4 ... 10 in steps of 10^0.25): the largest layer twist grows from 34
// to 46 degrees up to P/P_o = 1 while tilt <= 0.11, bend <= 0.13 and H = 6.0-6.35 (the fresh bonds
// push the layers apart); at P/P_o = 3.2 H drops to 4.94 and the bend reaches 0.33; at 10, H = 4.83.
TEST(Column, PaperStopRuleTwistsBeforeItBuckles) {
  const Scene scene = column_scene({"solver.kind=explicit", "pressure.P_1=1e-4", "pressure.ratio=1.778",
                                    "pressure.P_max=10"});
  const Model model = Model::from_scene(scene);
  State s = build_initial_state(scene, model);
  const State start = s;
  const double initial_height = s.walls.top - s.walls.bottom;
  double straight_bend = 0.0;
  for (double p : pressure_steps(scene.pressure)) {
    equilibrate(s, model, p, scene.solver);
    const ColumnShape c = shape(start, s);
    if (p <= 0.5) {  // twisted, still straight and upright
      EXPECT_GT(c.largest_layer_twist, 20.0 * kDegree) << "P/P_o = " << p;
      EXPECT_LT(c.tilt, 0.2) << "P/P_o = " << p;
      EXPECT_LT(c.bend, 0.2) << "P/P_o = " << p;
      EXPECT_GT(c.height, 0.99 * initial_height) << "P/P_o = " << p;
      straight_bend = std::max(straight_bend, c.bend);
    }
    if (p > 5.0) {  // buckled: shorter by more than 15 %, bent more than it ever was while straight
      EXPECT_LT(c.height, 0.85 * initial_height) << "P/P_o = " << p;
      EXPECT_GT(c.bend, 2.0 * straight_bend) << "P/P_o = " << p;
    }
  }
}

// Measured (seed 1) at P/P_o = 1e-10: largest layer twist 49 degrees, tilt 0.49, bend 0.32, H = 5.47,
// no negative Hessian eigenvalue (a Newton that fitted every step's shift to the trust radius
// found another tipped minimum: twist 48 degrees, tilt 1.24, bend 0.44, H = 5.36). The load on one
// sphere, pi a^2 P = 5e-11 k (2a), is below the round-off of the bond forces (bundles of 37 springs
// carrying up to 1 k (2a) each), so Newton may end `stalled` at |F|max ~ 2e-10: a stationary point to
// round-off, which is what matters here. An upright column that only twisted would have tilt ~0.
// Newton alone: the default L-BFGS approach (the straight start is far from equilibrium) would leave
// the saddle by L-BFGS and test that instead.
TEST(Column, NewtonFindsNoStraightEquilibriumEvenWithoutLoad) {
  const Scene scene = column_scene({"solver.kind=newton", "solver.lbfgs_approach=0"});
  const Model model = Model::from_scene(scene);
  State s = build_initial_state(scene, model);
  const State start = s;
  const StepReport r = equilibrate(s, model, 1e-10, scene.solver);
  ASSERT_LT(r.last.residual.force_max, 1e-9) << r.message;
  EXPECT_EQ(r.last.negative_modes, 0) << r.last.message;
  const ColumnShape c = shape(start, s);
  const std::string seen = fmt::format("twist {:.1f} deg, tilt {:.3f}, bend {:.3f}, H {:.3f}", c.largest_layer_twist / kDegree,
                                       c.tilt, c.bend, c.height);
  EXPECT_GT(c.largest_layer_twist, 30.0 * kDegree) << seen;
  EXPECT_GT(c.tilt, 0.25) << seen;
  EXPECT_LT(c.height, 0.95 * (start.walls.top - start.walls.bottom)) << seen;
}

}  // namespace
}  // namespace oedo
