// Deposition: no overlap anywhere, exact N, every aggregate resting on something, trimming of
// self-overlap across the periodic faces, the volume fraction of the paper's sediment.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "build_test_util.hpp"
#include "oedo/build/sediment.hpp"
#include "oedo/scene/errors.hpp"

namespace oedo {
namespace {

Sediment deposit(const SedimentSpec& spec, std::uint64_t seed) {
  Rng shapes = make_stream(seed, RngStream::aggregates), drop = make_stream(seed, RngStream::deposition);
  return deposit_sediment(spec, shapes, drop);
}

double volume_fraction(const Sediment& s, double Lx, double Ly) {
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& p : s.position) {
    lo = std::min(lo, p.z());
    hi = std::max(hi, p.z());
  }
  return s.position.size() * (std::numbers::pi / 6.0) / (Lx * Ly * (hi - lo + 1.0));
}

std::vector<std::vector<int>> members(const Sediment& s) {
  std::vector<std::vector<int>> m(s.aggregates);
  for (int i = 0; i < static_cast<int>(s.aggregate.size()); ++i) m.at(s.aggregate[i]).push_back(i);
  return m;
}

// Every structural promise of the deposit, checked by brute force.
void check_deposit(const Sediment& s, const SedimentSpec& spec) {
  const PeriodicBox box = testing::lateral_box(spec.Lx, spec.Ly);
  ASSERT_EQ(static_cast<int>(s.position.size()), spec.N);
  ASSERT_EQ(s.aggregate.size(), s.position.size());
  EXPECT_GE(testing::min_pair_distance(s.position, box), 1.0 - 1e-9);
  for (const auto& p : s.position) {
    EXPECT_GE(p.z(), 0.5 - 1e-12);
    EXPECT_GE(p.x(), 0.0);
    EXPECT_LE(p.x(), spec.Lx);
    EXPECT_GE(p.y(), 0.0);
    EXPECT_LE(p.y(), spec.Ly);
  }
  const auto groups = members(s);
  int total = 0;
  for (int g = 0; g < s.aggregates; ++g) {
    const auto& m = groups[g];
    ASSERT_FALSE(m.empty()) << "aggregate " << g;
    ASSERT_LE(static_cast<int>(m.size()), spec.aggregate_size);
    total += static_cast<int>(m.size());
    // Ids increase with deposition order.
    if (g > 0) {
      EXPECT_GT(m.front(), groups[g - 1].back());
    }
    EXPECT_TRUE(testing::connected(s.position, m, box, spec.contact_distance + 1e-9)) << "aggregate " << g;
    // It fell until it touched: the bottom, or a sphere deposited before it.
    bool rests = false;
    for (int i : m) {
      if (std::abs(s.position[i].z() - 0.5) < 1e-9) rests = true;
      for (int j = 0; j < m.front() && !rests; ++j)
        if (std::abs(box.minimum_image(s.position[i] - s.position[j]).norm() - 1.0) < 1e-9) rests = true;
    }
    EXPECT_TRUE(rests) << "aggregate " << g << " hangs in the air";
  }
  EXPECT_EQ(total, spec.N);
  EXPECT_EQ(s.aggregates * spec.aggregate_size - s.trimmed - s.cut, spec.N);
}

TEST(Sediment, DefaultDepositIsConsistent) {
  const SedimentSpec spec;
  const Sediment s = deposit(spec, 1);
  check_deposit(s, spec);
  EXPECT_EQ(s.aggregates, (spec.N + spec.aggregate_size - 1) / spec.aggregate_size);
}

TEST(Sediment, WideAggregatesAreTrimmedUntilTheyClearTheirImages) {
  // Aggregates of 32 (R_g ~ 2.9) in a 4 x 4 box overlap their images almost always.
  SedimentSpec spec;
  spec.N = 300;
  spec.aggregate_size = 32;
  spec.Lx = spec.Ly = 4.0;
  const Sediment s = deposit(spec, 2);
  EXPECT_GT(s.trimmed, 0);
  check_deposit(s, spec);
  for (const auto& m : members(s)) {
    std::vector<Eigen::Vector3d> x;
    for (int i : m) x.push_back(s.position[i]);
    const auto hit = self_overlapping(x, spec.Lx, spec.Ly);
    EXPECT_EQ(std::count(hit.begin(), hit.end(), 1), 0);
  }
}

TEST(Sediment, GapAndOddSizes) {
  SedimentSpec spec;
  spec.N = 101;
  spec.aggregate_size = 7;
  spec.contact_distance = 1.05;
  spec.Lx = 6.0;
  spec.Ly = 8.0;
  check_deposit(deposit(spec, 3), spec);
}

// Single spheres: ballistic deposition with sticking at first contact, whose volume fraction is
// known (Vold; Jullien & Meakin: 0.146-0.15). An independent check of the fall itself.
TEST(Sediment, BallisticDepositionOfSpheres) {
  SedimentSpec spec;
  spec.N = 3000;
  spec.aggregate_size = 1;
  const Sediment s = deposit(spec, 4);
  EXPECT_GE(testing::min_pair_distance(s.position, testing::lateral_box(spec.Lx, spec.Ly)), 1.0 - 1e-9);
  EXPECT_NEAR(volume_fraction(s, spec.Lx, spec.Ly), 0.15, 0.02);
}

// The paper's sediment (L = 11, N = 500, N_a = 16) is said to have phi ~ 10^-2. This deposition
// gives 0.044 (sd 0.005 between seeds; 100 seeds measured); the band is the mean of 10 seeds,
// +- 5 standard errors. Aggregates falling without restructuring cannot be much looser: see
// docs/initial-states.md.
TEST(Sediment, VolumeFractionOfTheDefaultSediment) {
  const SedimentSpec spec;
  double sum = 0.0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) sum += volume_fraction(deposit(spec, seed), spec.Lx, spec.Ly);
  EXPECT_NEAR(sum / 10.0, 0.044, 0.008);
}

TEST(Sediment, SameSeedsSameDepositOtherSeedsDiffer) {
  const SedimentSpec spec;
  const Sediment a = deposit(spec, 5), b = deposit(spec, 5), c = deposit(spec, 6);
  EXPECT_EQ(a.position, b.position);
  EXPECT_EQ(a.aggregate, b.aggregate);
  EXPECT_NE(a.position, c.position);
}

TEST(Sediment, BadInputThrows) {
  SedimentSpec spec;
  spec.N = 0;
  EXPECT_THROW(deposit(spec, 1), InputError);
  spec = SedimentSpec{};
  spec.Lx = 1.5;
  EXPECT_THROW(deposit(spec, 1), InputError);
}

}  // namespace
}  // namespace oedo
