// The energy totals are compensated sums (compensated_sum.hpp): the bond energy of thousands of
// bonds comes out to about an ulp of its exact sum, so the difference of two nearby states'
// enthalpies is their real difference, not the rounding of two long running sums.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "oedo/energy/compensated_sum.hpp"
#include "oedo/energy/terms.hpp"
#include "support/small_sediment.hpp"

namespace oedo {
namespace {

double ulp(double x) { return std::nextafter(std::abs(x), std::numeric_limits<double>::infinity()) - std::abs(x); }

TEST(CompensatedSum, KeepsWhatAPlainSumLoses) {
  CompensatedSum s;
  double plain = 0.0;
  for (double x : {1e16, 1.0, -1e16}) {
    s.add(x);
    plain += x;
  }
  EXPECT_EQ(plain, 0.0);  // the 1 is lost against 1e16
  EXPECT_EQ(s.value(), 1.0);
}

TEST(CompensatedSum, MergedPartialSumsKeepTheirCompensation) {
  CompensatedSum first, second;
  long double exact = 0.0L;
  for (int k = 0; k < 1000; ++k) {
    const double x = 0.1 * k + 1e-9 / (k + 1);
    (k % 2 ? first : second).add(x);
    exact += x;
  }
  first.add(second);
  EXPECT_LE(std::abs(static_cast<long double>(first.value()) - exact), static_cast<long double>(ulp(first.value())));
}

TEST(CompensatedSum, AnInfiniteTermGivesAnInfiniteTotalNotNaN) {
  CompensatedSum s;
  s.add(1.0);
  s.add(std::numeric_limits<double>::infinity());
  s.add(2.0);
  EXPECT_EQ(s.value(), std::numeric_limits<double>::infinity());
}

// Against the exact sum of the same per-bond values: each bond's energy evaluated alone (a sum of
// one term is that term), added in long double. A plain running sum of the sediment's bonds
// missed it by many ulps; the compensated sum is within one.
TEST(EnergySums, TheBondEnergyIsTheSumOfItsBondsToAnUlp) {
  const testing::SmallSediment s = testing::small_sediment();
  ASSERT_GT(s.state.bonds.size(), 1000);
  const DofMap dofs = DofMap::build(s.state, s.model);
  Assembly none(dofs.size, Need::value);
  const double total = add_bond_energy(s.state, dofs, s.model, none);
  ASSERT_GT(total, 0.0);

  long double exact = 0.0L;
  State one = s.state;
  for (const Bond& b : s.state.bonds.bonds()) {
    one.bonds = BondList(s.state.size(), s.state.bonds.pins_per_sphere());
    one.bonds.add(b);
    Assembly a(dofs.size, Need::value);
    exact += add_bond_energy(one, dofs, s.model, a);
  }
  EXPECT_LE(std::abs(static_cast<long double>(total) - exact), static_cast<long double>(ulp(total)))
      << "total " << total << ", ulp " << ulp(total);
}

}  // namespace
}  // namespace oedo
