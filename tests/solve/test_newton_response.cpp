// Linear response: a bonded regular tetrahedron between piston walls, from its unloaded
// equilibrium. The Newton displacement at a small pressure must match K u = f (K the assembled
// Hessian with the wall contacts active, f the load increment) to first order: the difference
// must fall as P^2. Also checks that the symbolic factorization is reused while the pattern holds,
// and where the zero modes are counted (the tetrahedron with a rattler, a small sediment).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <numbers>

#include "oedo/energy/enthalpy.hpp"
#include "oedo/model/bond_pass.hpp"
#include "oedo/solve/newton.hpp"
#include "oedo/solve/residual.hpp"
#include "support/small_sediment.hpp"

namespace oedo {
namespace {

constexpr double kAlpha = 0.4;  // pin angle from the contact axis
constexpr double kTwist = 0.7;  // azimuth of a pin's partner ahead of its own [rad]
constexpr int kRing = 4;        // bonds per contact

/// Each contact gets a bundle: a uniform ring of pins on one sphere, and on the other a ring
/// turned by kTwist, so that every bond is the same length and leans the same way around the
/// axis. Leaning bonds resist shear and twist by their stretch alone, so at the edge d* where
/// every bond is at rest the regular tetrahedron is a stress-free and stable equilibrium (bonds
/// parallel to the axis would resist shear only through their tension, which a bundle balanced
/// at zero load cannot have of one sign).
struct Tetrahedron {
  Model model;
  State state;
  double edge = 0.0;
};

/// with_rattler: a fifth sphere halfway between the walls, far from the tetrahedron, touching
/// nothing.
Tetrahedron bonded_tetrahedron(bool with_rattler = false) {
  Scene scene;
  scene.bonds.mode = BondMode::permanent;
  scene.loading.model = LoadingModel::piston;
  Tetrahedron t;
  t.model = Model::from_scene(scene);
  const double a = t.model.a, l_o = t.model.l_o;
  const double lean = 2.0 * a * std::sin(kAlpha) * std::sin(0.5 * kTwist);
  t.edge = 2.0 * a * std::cos(kAlpha) + std::sqrt(l_o * l_o - lean * lean);

  const Eigen::Vector3d centre(3.0, 3.0, 1.0);
  std::vector<Eigen::Vector3d> unit;  // regular tetrahedron of edge 1, base at z = 0
  for (int k = 0; k < 3; ++k) {
    const double phi = 2.0 * std::numbers::pi * k / 3.0 + 0.4;
    unit.emplace_back(std::cos(phi) / std::sqrt(3.0), std::sin(phi) / std::sqrt(3.0), 0.0);
  }
  unit.emplace_back(0.0, 0.0, std::sqrt(2.0 / 3.0));

  State& s = t.state;
  s.box.length = Eigen::Vector3d(6.0, 6.0, 0.0);
  s.pins_per_sphere = 3 * kRing;
  std::vector<Eigen::Vector3d> pins(4 * s.pins_per_sphere, Eigen::Vector3d::Zero());
  std::vector<int> next(4, 0);
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) {
      const Eigen::Vector3d n = (unit[j] - unit[i]).normalized();
      const Eigen::Vector3d e1 = n.cross(Eigen::Vector3d(0.3, 0.7, 0.2)).normalized(), e2 = n.cross(e1);
      auto side = [&](double phi) { return std::sin(kAlpha) * (std::cos(phi) * e1 + std::sin(phi) * e2); };
      for (int k = 0; k < kRing; ++k) {
        const double phi = 2.0 * std::numbers::pi * k / kRing;
        pins[i * s.pins_per_sphere + next[i]++] = std::cos(kAlpha) * n + side(phi);
        pins[j * s.pins_per_sphere + next[j]++] = -std::cos(kAlpha) * n + side(phi + kTwist);
      }
    }
  // Bonds form at edge 1.2 (each pin's partner, kTwist ahead, is its nearest free pin: the next
  // one is 2 pi / kRing - kTwist behind), then the spheres move out to d*.
  for (const auto& u : unit) s.position.push_back(centre + 1.2 * u);
  const double top = centre.z() + t.edge * unit[3].z() + a;
  if (with_rattler) {
    s.position.emplace_back(0.5, 0.5, 0.5 * (centre.z() - a + top));
    pins.resize(pins.size() + s.pins_per_sphere, Eigen::Vector3d::UnitZ());
  }
  s.set_pins(std::move(pins));
  const int n = s.size();
  s.orientation.assign(n, Eigen::Quaterniond::Identity());
  s.aggregate.assign(n, 0);
  s.bonds = BondList(n, s.pins_per_sphere);
  create_bonds(s, t.model);
  for (int i = 0; i < 4; ++i) s.position[i] = centre + t.edge * unit[i];
  s.has_walls = true;
  s.walls = {centre.z() - a, top};  // touching, no overlap
  return t;
}

/// Tangent displacement from `from` to `to` in the DofMap's coordinates.
Eigen::VectorXd displacement(const State& from, const State& to, const DofMap& dofs) {
  Eigen::VectorXd u = Eigen::VectorXd::Zero(dofs.size);
  for (int i = 0; i < from.size(); ++i) {
    u.segment<3>(dofs.translation[i]) = to.position[i] - from.position[i];
    if (dofs.rotation[i] >= 0) {
      const Eigen::AngleAxisd r(to.orientation[i] * from.orientation[i].conjugate());
      u.segment<3>(dofs.rotation[i]) = r.angle() * r.axis();
    }
  }
  u[dofs.wall_bottom] = to.walls.bottom - from.walls.bottom;
  u[dofs.wall_top] = to.walls.top - from.walls.top;
  return u;
}

TEST(NewtonResponse, TetrahedronMatchesLinearResponseToFirstOrder) {
  const Tetrahedron tet = bonded_tetrahedron();
  const Model& m = tet.model;
  const State& x0 = tet.state;
  ASSERT_EQ(x0.bonds.size(), 6 * kRing);
  const DofMap dofs = DofMap::build(x0, m);
  ASSERT_EQ(dofs.size, 4 * 6 + 2);

  // The start is the unloaded equilibrium.
  const Evaluation ev0 = Enthalpy(m, 0.0).evaluate(x0, dofs, Need::gradient);
  EXPECT_LT(measure_residual(ev0.gradient, dofs, residual_scales(x0, m, 0.0)).relative, 1e-12);

  // K with the four wall contacts active (walls pressed in by 1e-12: the wall law's curvature is
  // k_c for any positive overlap, and the 1e-12 force is far below what the test resolves).
  State pressed = x0;
  pressed.walls.bottom += 1e-12;
  pressed.walls.top -= 1e-12;
  const Evaluation evk = Enthalpy(m, 0.0).evaluate(pressed, dofs, Need::hessian);
  ASSERT_EQ(evk.wall_contacts, 4);
  const Eigen::MatrixXd k = Eigen::MatrixXd(evk.hessian(dofs.size));
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(k);
  const double top = eig.eigenvalues().cwiseAbs().maxCoeff();
  std::vector<int> range;
  for (int c = 0; c < dofs.size; ++c)
    if (std::abs(eig.eigenvalues()[c]) > 1e-9 * top) range.push_back(c);
  ASSERT_GT(eig.eigenvalues().minCoeff(), -1e-9 * top) << "the unloaded equilibrium must be stable";
  // Zero modes: at least the three translations of everything and the spin of the tetrahedron
  // about z; stress-free bundles add some where the spheres spin together in place (a common
  // rotation moves every pin across its bond, which costs nothing at first order at zero tension).
  const int zero_modes = dofs.size - static_cast<int>(range.size());
  EXPECT_GE(zero_modes, 4);
  Eigen::MatrixXd q(dofs.size, range.size());
  for (std::size_t c = 0; c < range.size(); ++c) q.col(c) = eig.eigenvectors().col(range[c]);
  auto project = [&](const Eigen::VectorXd& v) { return Eigen::VectorXd(q * (q.transpose() * v)); };
  auto pseudo_solve = [&](const Eigen::VectorXd& f) {
    Eigen::VectorXd coeff = q.transpose() * f;
    for (std::size_t c = 0; c < range.size(); ++c) coeff[c] /= eig.eigenvalues()[range[c]];
    return Eigen::VectorXd(q * coeff);
  };

  // Small enough that the bonds' tension (geometric stiffness ~ P A / l_o per contact) stays well
  // below K's softest elastic mode.
  std::vector<double> error, relative;
  for (double p : {1e-4, 5e-5}) {
    const double pressure = p * m.P_o;
    Eigen::VectorXd f = Eigen::VectorXd::Zero(dofs.size);
    f[dofs.wall_bottom] = pressure * x0.box.area();  // -dH/dh of the load: the piston pushes in
    f[dofs.wall_top] = -pressure * x0.box.area();
    const Eigen::VectorXd u_linear = pseudo_solve(f);

    State x = x0;
    NewtonOptions options;
    // At this small load the round-off floor is near 1e-10: a wall contact's force k_c delta
    // cannot be resolved below k_c ulp(z) ~ 1e-14, against pi a^2 P ~ 5e-5.
    options.tolerance = 1e-9;
    NewtonStatistics stats;
    const MinimizeSummary r = minimize_newton(x, dofs, Enthalpy(m, pressure), options, &stats);
    ASSERT_EQ(r.termination, Termination::converged) << r.message;
    EXPECT_TRUE(r.certified) << r.message;
    // Contacts appear once (no wall contact at the start, four after the first step): two
    // patterns, two analyses, however many factorizations.
    EXPECT_LE(stats.analyses, 2);
    EXPECT_GT(stats.factorizations, stats.analyses);
    const Eigen::VectorXd u = project(displacement(x0, x, dofs));
    error.push_back((u - u_linear).norm());
    relative.push_back(error.back() / u_linear.norm());
    std::printf("[ newton ] tetrahedron P/P_o = %g: |u| %.4g, |u - K^+ f| %.4g (relative %.3g), %d zero modes "
                "in K, %d iterations, %d factorizations, %d analyses, %.2g s\n",
                p, u.norm(), error.back(), relative.back(), zero_modes, r.iterations, stats.factorizations,
                stats.analyses, r.seconds);
  }
  EXPECT_LT(relative[0], 0.1);  // first order: the remainder is a small fraction of u
  EXPECT_GT(error[1], 0.0);
  // Halving P divides the second-order remainder by 4 (3 to 5 allows for the third-order term).
  const double ratio = error[0] / error[1];
  EXPECT_GT(ratio, 3.0);
  EXPECT_LT(ratio, 5.0);
}

TEST(NewtonResponse, RattlerBesideTheTetrahedronIsAZeroModeAndStaysPut) {
  const Tetrahedron tet = bonded_tetrahedron(true);
  const Model& m = tet.model;
  State x = tet.state;
  ASSERT_EQ(x.size(), 5);
  ASSERT_EQ(x.bonds.size(), 6 * kRing);
  const DofMap dofs = DofMap::build(x, m);
  ASSERT_LT(dofs.rotation[4], 0) << "the rattler carries no bond, so no rotation";
  const Eigen::Vector3d rattler = x.position[4];
  NewtonOptions options;
  options.tolerance = 1e-9;
  NewtonStatistics stats;
  const MinimizeSummary r = minimize_newton(x, dofs, Enthalpy(m, 1e-4 * m.P_o), options, &stats);
  EXPECT_EQ(r.termination, Termination::converged) << r.message;
  EXPECT_TRUE(r.certified) << r.message;
  // Nothing acts on the rattler: zero gradient and zero Hessian rows, so its step is exactly 0.
  EXPECT_EQ(x.position[4], rattler);
  // Its three translations and the tetrahedron's spin about z, besides the three pinned ones.
  EXPECT_GE(stats.near_zero_modes, 4) << r.message;
  EXPECT_EQ(r.zero_modes, 3 + stats.near_zero_modes);
  std::printf("[ newton ] tetrahedron + rattler: %d zero modes, %d iterations, %.2g s\n", r.zero_modes, r.iterations,
              r.seconds);
}

TEST(NewtonResponse, ZeroModesCountedAfterwardsMatchTheMinimizationsOwnCount) {
  const Tetrahedron tet = bonded_tetrahedron(true);
  const Model& m = tet.model;
  const DofMap dofs = DofMap::build(tet.state, m);
  const Enthalpy enthalpy(m, 1e-4 * m.P_o);
  NewtonOptions counting;
  counting.tolerance = 1e-9;
  NewtonOptions deferred = counting;
  deferred.count_zero_modes = false;
  State a = tet.state, b = tet.state;
  NewtonStatistics stats;
  const MinimizeSummary ra = minimize_newton(a, dofs, enthalpy, counting, &stats);
  const MinimizeSummary rb = minimize_newton(b, dofs, enthalpy, deferred);
  ASSERT_TRUE(ra.certified) << ra.message;
  // The count does not steer the minimization: same path, same certificate, the count left out.
  EXPECT_TRUE(rb.certified) << rb.message;
  EXPECT_EQ(rb.iterations, ra.iterations);
  EXPECT_EQ(rb.negative_modes, 0);
  EXPECT_EQ(rb.zero_modes, -1);
  EXPECT_GE(ra.zero_modes, 7) << ra.message;
  EXPECT_EQ(count_zero_modes(b, dofs, enthalpy, deferred), ra.zero_modes);
}

// A compaction's passes defer the count (equilibrate counts after the last one), but Newton's
// certification tries S H S - shift I first, and where that exists nothing is near zero: the count
// (the pinned translations alone) comes with the certificate, and it must be the one a full count
// gives. A settled sediment is that usual case; the rattler above is the other (-1, counted later).
TEST(NewtonResponse, CertificationCountsTheZeroModesWhenNoneIsNearZero) {
  const testing::SmallSediment s = testing::small_sediment();
  const DofMap dofs = DofMap::build(s.state, s.model);
  const Enthalpy enthalpy(s.model, 0.01 * s.model.P_o);
  NewtonOptions counting;
  NewtonOptions deferred = counting;
  deferred.count_zero_modes = false;
  State a = s.state, b = s.state;
  const MinimizeSummary ra = minimize_newton(a, dofs, enthalpy, counting);
  const MinimizeSummary rb = minimize_newton(b, dofs, enthalpy, deferred);
  ASSERT_TRUE(ra.certified) << ra.message;
  ASSERT_EQ(ra.zero_modes, 3) << "the fixture should have no near-zero mode: " << ra.message;
  EXPECT_TRUE(rb.certified) << rb.message;
  EXPECT_EQ(rb.iterations, ra.iterations);
  EXPECT_EQ(rb.zero_modes, 3) << rb.message;
  EXPECT_EQ(count_zero_modes(b, dofs, enthalpy, deferred), 3);
  std::printf("[ newton ] 64-sphere sediment: %d iterations, %.2g s\n", rb.iterations, rb.seconds);
}

}  // namespace
}  // namespace oedo
