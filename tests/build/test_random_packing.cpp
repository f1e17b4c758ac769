// Random sequential addition of spheres: no overlap (minimum image), inside the box, the
// requested volume fraction, a clear error past what RSA can reach.
#include <gtest/gtest.h>

#include <numbers>

#include "build_test_util.hpp"
#include "oedo/build/random_packing.hpp"
#include "oedo/scene/errors.hpp"

namespace oedo {
namespace {

TEST(RandomPacking, BulkBoxAtPhiPointThree) {
  PeriodicBox box;
  box.periodic_z = true;
  box.length = {11.0, 11.0, height_for_volume_fraction(500, 11.0, 11.0, 0.3)};
  EXPECT_NEAR(500 * (std::numbers::pi / 6.0) / (box.length.prod()), 0.3, 1e-12);
  Rng rng = make_stream(1, 4);
  const auto x = random_packing(500, box, rng);
  ASSERT_EQ(x.size(), 500u);
  EXPECT_GE(testing::min_pair_distance(x, box), 1.0 - 1e-9);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : x) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_GE(p[c], 0.0);
      EXPECT_LT(p[c], box.length[c]);
    }
    mean += p / 500.0;
  }
  // Uniform: the mean position is the box centre to within a few sd (L / sqrt(12 * 500)).
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(mean[c], box.length[c] / 2.0, 5.0 * box.length[c] / std::sqrt(6000.0));
}

TEST(RandomPacking, ColumnKeepsCentresARadiusFromTheEnds) {
  PeriodicBox box;
  box.length = {11.0, 11.0, height_for_volume_fraction(400, 11.0, 11.0, 0.2)};
  Rng rng = make_stream(2, 4);
  const auto x = random_packing(400, box, rng);
  EXPECT_GE(testing::min_pair_distance(x, box), 1.0 - 1e-9);
  for (const auto& p : x) {
    EXPECT_GE(p.z(), 0.5);
    EXPECT_LE(p.z(), box.length.z() - 0.5);
  }
}

TEST(RandomPacking, TooDenseThrowsNamingPhi) {
  PeriodicBox box;
  box.periodic_z = true;
  box.length = {11.0, 11.0, height_for_volume_fraction(500, 11.0, 11.0, 0.45)};
  Rng rng = make_stream(3, 4);
  try {
    random_packing(500, box, rng);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("initial.phi"), std::string::npos) << e.what();
  }
}

TEST(RandomPacking, Deterministic) {
  PeriodicBox box;
  box.periodic_z = true;
  box.length = {11.0, 11.0, 20.0};
  Rng a = make_stream(4, 4), b = make_stream(4, 4), c = make_stream(5, 4);
  const auto x = random_packing(300, box, a);
  EXPECT_EQ(x, random_packing(300, box, b));
  EXPECT_NE(x, random_packing(300, box, c));
}

}  // namespace
}  // namespace oedo
