// Streams: reproducible and independent of each other. Distributions: uniform on [0, 1), on
// integers, on the unit sphere and on SO(3) (Haar).
#include <gtest/gtest.h>

#include "oedo/build/rng.hpp"

namespace oedo {
namespace {

TEST(Rng, SameSeedAndStreamRepeat) {
  Rng a = make_stream(42, 3), b = make_stream(42, 3);
  for (int k = 0; k < 100; ++k) ASSERT_EQ(a(), b());
}

TEST(Rng, StreamsAndSeedsDiffer) {
  const std::uint64_t base = make_stream(42, 3)();
  EXPECT_NE(base, make_stream(42, 4)());
  EXPECT_NE(base, make_stream(43, 3)());
  // The high halves take part too: seeds equal in their low 32 bits still differ.
  EXPECT_NE(make_stream(1, 0)(), make_stream(1 + (std::uint64_t(1) << 32), 0)());
}

TEST(Rng, Uniform01InRangeWithMeanHalf) {
  Rng rng = make_stream(1, 1);
  double sum = 0.0;
  const int n = 100000;
  for (int k = 0; k < n; ++k) {
    const double u = uniform01(rng);
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
  }
  EXPECT_NEAR(sum / n, 0.5, 5.0 * std::sqrt(1.0 / 12.0 / n));
}

TEST(Rng, UniformIndexCoversRangeEvenly) {
  Rng rng = make_stream(1, 2);
  std::vector<int> count(7, 0);
  const int n = 70000;
  for (int k = 0; k < n; ++k) {
    const auto i = uniform_index(rng, 7);
    ASSERT_LT(i, 7u);
    ++count[i];
  }
  for (int c : count) EXPECT_NEAR(c, n / 7.0, 5.0 * std::sqrt(n / 7.0));
}

TEST(Rng, UnitVectorsAreUnitAndIsotropic) {
  Rng rng = make_stream(1, 3);
  const int n = 100000;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d u = random_unit_vector(rng);
    ASSERT_NEAR(u.norm(), 1.0, 1e-14);
    mean += u / n;
    second += u * u.transpose() / n;
  }
  // Per component: sd of the mean 1/sqrt(3n) = 0.0018; of <u_i u_j> at most sqrt(4/45 / n) = 0.001.
  EXPECT_LT(mean.cwiseAbs().maxCoeff(), 0.01);
  EXPECT_LT((second - Eigen::Matrix3d::Identity() / 3.0).cwiseAbs().maxCoeff(), 0.006);
}

TEST(Rng, RotationsAreUnitAndHaarDistributed) {
  Rng rng = make_stream(1, 4);
  const int n = 50000;
  Eigen::Matrix3d mean = Eigen::Matrix3d::Zero();
  double cos_angle = 0.0, cos2 = 0.0;
  for (int k = 0; k < n; ++k) {
    const Eigen::Quaterniond q = random_rotation(rng);
    ASSERT_NEAR(q.norm(), 1.0, 1e-14);
    const Eigen::Matrix3d R = q.toRotationMatrix();
    mean += R / n;
    const double c = (R.trace() - 1.0) / 2.0;  // cosine of the rotation angle
    cos_angle += c / n;
    cos2 += c * c / n;
  }
  // Haar measure: E[R] = 0; the angle has density (1 - cos w) / pi, so E[cos w] = -1/2 and
  // E[cos^2 w] = 1/2. A rotation about a fixed axis, or a uniform angle, fails these.
  EXPECT_LT(mean.cwiseAbs().maxCoeff(), 0.015);
  EXPECT_NEAR(cos_angle, -0.5, 0.01);
  EXPECT_NEAR(cos2, 0.5, 0.01);
}

}  // namespace
}  // namespace oedo
