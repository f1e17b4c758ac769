// MinimumImage, the pair loops' minimum image, against PeriodicBox::minimum_image: the same bits
// for every separation not within an ulp of half a period (where the two roundings could pick
// different images of a pair that is far out of reach anyway), the sign of zero included.
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <random>

#include "oedo/model/box.hpp"

namespace oedo {
namespace {

void expect_same_bits(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  for (int c = 0; c < 3; ++c)
    EXPECT_EQ(std::bit_cast<std::uint64_t>(a[c]), std::bit_cast<std::uint64_t>(b[c]))
        << "component " << c << ": " << a[c] << " against " << b[c];
}

TEST(MinimumImage, EqualsTheBoxsMinimumImageBitForBit) {
  for (const bool periodic_z : {false, true}) {
    PeriodicBox box;
    box.length = {4.7, 11.0, 6.3};
    box.periodic_z = periodic_z;
    const MinimumImage image(box);
    std::mt19937_64 rng(3);
    // Separations of unwrapped positions: up to a million periods away, never near a half period.
    std::uniform_real_distribution<double> periods(-1e6, 1e6), within(-0.49, 0.49);
    for (int k = 0; k < 20000; ++k) {
      Eigen::Vector3d d;
      for (int c = 0; c < 3; ++c) d[c] = (std::round(periods(rng)) + within(rng)) * box.length[c];
      expect_same_bits(image(d), box.minimum_image(d));
    }
    for (const double zero : {0.0, -0.0, 1e-300, -1e-300, 5e-324, -5e-324})
      expect_same_bits(image(Eigen::Vector3d(zero, -zero, zero)), box.minimum_image(Eigen::Vector3d(zero, -zero, zero)));
  }
}

}  // namespace
}  // namespace oedo
