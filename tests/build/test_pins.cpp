// Pins: count, separation, uniform coverage, exactness of the accelerated sampler (no free
// direction is ever ruled out), determinism, and the InputError when they cannot fit.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "oedo/build/pins.hpp"
#include "oedo/scene/errors.hpp"

namespace oedo {
namespace {

double min_angle(const std::vector<Eigen::Vector3d>& p) {
  double best = std::numbers::pi;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j)
      best = std::min(best, std::acos(std::clamp(p[i].dot(p[j]), -1.0, 1.0)));
  return best;
}

TEST(Pins, CountUnitLengthAndSeparation) {
  Rng rng = make_stream(5, 1);
  PinSampler sampler(200, 0.2);
  for (int s = 0; s < 20; ++s) {
    const auto pins = sampler.sample(rng);
    ASSERT_EQ(pins.size(), 200u);
    for (const auto& u : pins) ASSERT_NEAR(u.norm(), 1.0, 1e-14);
    EXPECT_GT(min_angle(pins), 0.2);
  }
}

TEST(Pins, OtherCountsAndAngles) {
  Rng rng = make_stream(5, 2);
  for (auto [n, theta] :
       {std::pair{1, 0.2}, std::pair{6, 1.0}, std::pair{400, 0.14}, std::pair{50, 0.0}, std::pair{2, 2.5}}) {
    const auto pins = place_pins(n, theta, rng);
    ASSERT_EQ(static_cast<int>(pins.size()), n);
    if (n > 1) {
      EXPECT_GT(min_angle(pins), theta) << n << " pins, theta_min " << theta;
    }
  }
  EXPECT_TRUE(place_pins(0, 0.2, rng).empty());
}

// Moments and an equal-area chi-square of the pins of many spheres: <u> ~ 0, <u u^T> ~ I/3,
// <x^4 + y^4 + z^4> ~ 3/5, and 120 equal-area (z, phi) cells filled evenly. A hemispherical
// generator fails the mean, a uniform polar angle fails <u u^T> (<z^2> = 1/2), and a cube-map
// proposal without its area correction (face corners 5x denser) the fourth moment and chi-square.
// Near jamming the last pins fill whatever gaps are left, which hides a biased proposal, so the
// proposal is tested at low coverage (20 pins) and the filled sphere (200) separately.
void expect_uniform(int n_t, int spheres, std::uint64_t seed) {
  Rng rng = make_stream(seed, 1);
  PinSampler sampler(n_t, 0.2);
  const int nz = 10, nphi = 12;
  std::vector<int> cell(nz * nphi, 0);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  double fourth = 0.0;
  int n = 0;
  for (int s = 0; s < spheres; ++s)
    for (const auto& u : sampler.sample(rng)) {
      mean += u;
      second += u * u.transpose();
      fourth += std::pow(u.x(), 4) + std::pow(u.y(), 4) + std::pow(u.z(), 4);
      const int iz = std::min(static_cast<int>((u.z() + 1.0) / 2.0 * nz), nz - 1);
      const double phi = std::atan2(u.y(), u.x()) + std::numbers::pi;
      const int ip = std::min(static_cast<int>(phi / (2.0 * std::numbers::pi) * nphi), nphi - 1);
      ++cell[iz * nphi + ip];
      ++n;
    }
  mean /= n;
  second /= n;
  fourth /= n;
  // For 40000 independent points the sd are 0.0029 (mean), 0.0015 (second), 0.0007 (fourth);
  // pins on one sphere are anticorrelated, which only narrows them: these bounds are > 3 sd.
  EXPECT_LT(mean.cwiseAbs().maxCoeff(), 0.01) << n_t << " pins";
  EXPECT_LT((second - Eigen::Matrix3d::Identity() / 3.0).cwiseAbs().maxCoeff(), 0.006) << n_t << " pins";
  EXPECT_NEAR(fourth, 0.6, 0.003) << n_t << " pins";
  const double expected = static_cast<double>(n) / cell.size();
  double chi2 = 0.0;
  for (int c : cell) chi2 += (c - expected) * (c - expected) / expected;
  // 119 degrees of freedom: mean 119, sd 15.4 for independent points.
  EXPECT_LT(chi2, 119.0 + 5.0 * 15.4) << n_t << " pins";
}

TEST(Pins, ProposalIsUniform) { expect_uniform(20, 2000, 6); }
TEST(Pins, FilledSpheresAreUniform) { expect_uniform(200, 200, 7); }

// The sampler draws only from cells it has not ruled out. It is exact only if no direction that
// a new pin could still take lies in a ruled-out cell: probe the sphere densely after filling.
TEST(Pins, RuledOutCellsHoldNoFreeDirection) {
  Rng rng = make_stream(7, 1);
  Rng probe = make_stream(7, 2);
  const double theta = 0.2;
  PinSampler sampler(205, theta);
  int free_seen = 0;
  for (int s = 0; s < 10; ++s) {
    const auto pins = sampler.sample(rng);
    for (int k = 0; k < 200000; ++k) {
      const Eigen::Vector3d u = random_unit_vector(probe);
      bool free = true;
      for (const auto& p : pins)
        if (p.dot(u) >= std::cos(theta)) {
          free = false;
          break;
        }
      if (!free) continue;
      ++free_seen;
      ASSERT_TRUE(sampler.live(u)) << "free direction in a ruled-out cell";
    }
  }
  EXPECT_GT(free_seen, 0);  // the probe did test something
}

TEST(Pins, SameStreamSamePins) {
  Rng a = make_stream(9, 1), b = make_stream(9, 1), c = make_stream(10, 1);
  const auto pa = place_pins(200, 0.2, a);
  EXPECT_EQ(pa, place_pins(200, 0.2, b));
  EXPECT_NE(pa, place_pins(200, 0.2, c));
}

// The scene check refuses coverages above the jamming value 0.547 (src/scene/validate.cpp); just
// below it placement must still succeed, or the check would let through scenes that cannot build.
TEST(Pins, CoverageJustBelowTheValidatedBoundIsPlaced) {
  Rng rng = make_stream(12, 1);
  const double theta = 0.2;
  const int n = static_cast<int>(2.0 * 0.535 / (1.0 - std::cos(theta / 2.0)));  // 214 pins
  const auto pins = place_pins(n, theta, rng);
  EXPECT_EQ(static_cast<int>(pins.size()), n);
  EXPECT_GT(min_angle(pins), theta);
}

TEST(Pins, TooManyPinsThrowsNamingTheKeys) {
  Rng rng = make_stream(11, 1);
  // 300 caps of angular radius 0.1 would cover 0.75 of the sphere, far past RSA jamming (0.55).
  try {
    place_pins(300, 0.2, rng);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("system.n_t = 300"), std::string::npos) << what;
    EXPECT_NE(what.find("system.theta_min = 0.2"), std::string::npos) << what;
    EXPECT_NE(what.find("fewer pins"), std::string::npos) << what;
  }
  EXPECT_THROW(place_pins(-1, 0.2, rng), InputError);
  EXPECT_THROW(place_pins(10, -0.1, rng), InputError);
  EXPECT_THROW(place_pins(10, 4.0, rng), InputError);
}

}  // namespace
}  // namespace oedo
