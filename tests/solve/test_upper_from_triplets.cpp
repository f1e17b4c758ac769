// upper_from_triplets (src/solve/cholmod_wrap.hpp): the Hessian's triplets summed into its upper
// triangle. Duplicates are summed in triplet order, so the sums are those of a plain running sum
// over the triplets, bit for bit, and the split over threads changes nothing.
#include <gtest/gtest.h>

#include <map>
#include <random>
#include <utility>
#include <vector>

#include "oedo/energy/enthalpy.hpp"
#include "solve/cholmod_wrap.hpp"
#include "support/small_sediment.hpp"

namespace oedo::detail {
namespace {

using Triplets = std::vector<Eigen::Triplet<double>>;

/// Many duplicates (a few hundred distinct entries among thousands), values of mixed magnitude so
/// that the order of the sums shows in the last bits, and entries below the diagonal to skip.
Triplets random_triplets(int n, std::size_t count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> index(0, n - 1);
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0), exponent(-8.0, 8.0);
  Triplets t;
  for (std::size_t k = 0; k < count; ++k)
    t.emplace_back(index(rng), index(rng), mantissa(rng) * std::pow(10.0, exponent(rng)));
  return t;
}

void expect_identical(const Eigen::SparseMatrix<double>& a, const Eigen::SparseMatrix<double>& b) {
  ASSERT_EQ(a.cols(), b.cols());
  ASSERT_EQ(a.nonZeros(), b.nonZeros());
  for (Eigen::Index c = 0; c <= a.cols(); ++c) ASSERT_EQ(a.outerIndexPtr()[c], b.outerIndexPtr()[c]) << c;
  for (Eigen::Index k = 0; k < a.nonZeros(); ++k) {
    ASSERT_EQ(a.innerIndexPtr()[k], b.innerIndexPtr()[k]) << k;
    ASSERT_EQ(a.valuePtr()[k], b.valuePtr()[k]) << k;  // exact: the same sums in the same order
  }
}

/// The triplets on or above the diagonal as a plain running sum in triplet order, column-major.
std::map<std::pair<int, int>, double> running_sums(const Triplets& t) {
  std::map<std::pair<int, int>, double> running;  // (col, row): column-major, rows sorted
  for (const auto& e : t)
    if (e.row() <= e.col()) {
      auto [it, fresh] = running.try_emplace({e.col(), e.row()}, e.value());
      if (!fresh) it->second += e.value();
    }
  return running;
}

/// upper_from_triplets holds exactly the running sums, in compressed column order.
void expect_running_sums(const Triplets& t, int n) {
  const auto running = running_sums(t);
  const Eigen::SparseMatrix<double> h = upper_from_triplets(t, n);
  ASSERT_EQ(h.cols(), n);
  ASSERT_EQ(h.nonZeros(), static_cast<Eigen::Index>(running.size()));
  Eigen::Index k = 0;
  for (const auto& [cr, v] : running) {
    EXPECT_GE(k, h.outerIndexPtr()[cr.first]);
    EXPECT_LT(k, h.outerIndexPtr()[cr.first + 1]);
    ASSERT_EQ(h.innerIndexPtr()[k], cr.second) << "col " << cr.first;
    ASSERT_EQ(h.valuePtr()[k], v) << "col " << cr.first << " row " << cr.second;  // exact: the same order
    ++k;
  }
}

TEST(UpperFromTriplets, SumsDuplicatesInTripletOrderAndSkipsTheLowerTriangle) {
  expect_running_sums(random_triplets(40, 20000, 1), 40);
}

TEST(UpperFromTriplets, EmptyAndAllBelowTheDiagonalGiveAnEmptyMatrix) {
  expect_running_sums({}, 5);
  expect_running_sums({{3, 1, 2.0}, {4, 0, -1.0}}, 5);
}

// A real Hessian's blocks: pairs of spheres, rotations, the walls.
TEST(UpperFromTriplets, ASedimentHessianIsItsRunningSums) {
  const testing::SmallSediment s = testing::small_sediment();
  const DofMap dofs = DofMap::build(s.state, s.model);
  const Evaluation ev = Enthalpy(s.model, 0.3 * s.model.P_o).evaluate(s.state, dofs, Need::hessian);
  ASSERT_GT(ev.triplets.size(), 1000u);
  expect_running_sums(ev.triplets, dofs.size);
}

TEST(UpperFromTriplets, AnyThreadCountGivesTheSerialResultBitForBit) {
  for (const auto& [n, count] : std::vector<std::pair<int, std::size_t>>{{40, 20000}, {3002, 100000}, {7, 5000}}) {
    const Triplets t = random_triplets(n, count, static_cast<std::uint64_t>(n));
    const Eigen::SparseMatrix<double> serial = upper_from_triplets(t, n, 1);
    for (int threads : {2, 3, 8}) {
      SCOPED_TRACE(::testing::Message() << "n " << n << ", " << threads << " threads");
      expect_identical(upper_from_triplets(t, n, threads), serial);
    }
  }
}

TEST(UpperFromTriplets, ASedimentHessianOnTwoThreadsIsTheSerialOne) {
  const testing::SmallSediment s = testing::small_sediment();
  const DofMap dofs = DofMap::build(s.state, s.model);
  const Evaluation ev = Enthalpy(s.model, 0.3 * s.model.P_o, 2).evaluate(s.state, dofs, Need::hessian);
  ASSERT_GT(ev.triplets.size(), 4096u) << "too few triplets to take the parallel path";
  expect_identical(upper_from_triplets(ev.triplets, dofs.size, 2), upper_from_triplets(ev.triplets, dofs.size, 1));
}

}  // namespace
}  // namespace oedo::detail
