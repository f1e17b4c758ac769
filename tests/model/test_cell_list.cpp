// The cell list finds exactly the pairs a brute-force minimum-image search finds, in boxes with
// many cells and with so few cells that neighbour offsets alias.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "oedo/model/cell_list.hpp"

namespace oedo {
namespace {

std::vector<std::pair<int, int>> brute_force(const PeriodicBox& box, const std::vector<Eigen::Vector3d>& x,
                                             double cutoff) {
  std::vector<std::pair<int, int>> pairs;
  for (int i = 0; i < static_cast<int>(x.size()); ++i)
    for (int j = i + 1; j < static_cast<int>(x.size()); ++j)
      if (box.minimum_image(x[j] - x[i]).norm() < cutoff) pairs.emplace_back(i, j);
  return pairs;
}

struct BoxCase {
  double lx, ly, lz;
  bool periodic_z;
  double cutoff;
};

class CellListMatchesBruteForce : public ::testing::TestWithParam<BoxCase> {};

TEST_P(CellListMatchesBruteForce, SamePairsAndSeparations) {
  const BoxCase c = GetParam();
  PeriodicBox box;
  box.length = {c.lx, c.ly, c.lz};
  box.periodic_z = c.periodic_z;
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3d> x(400);
  // Some positions outside the primary cell: the list must wrap them.
  for (auto& p : x) p = {c.lx * (2.0 * u(rng) - 0.5), c.ly * (2.0 * u(rng) - 0.5), c.lz * u(rng)};
  const auto expected = brute_force(box, x, c.cutoff);
  ASSERT_GT(expected.size(), 10u);
  CellList cells(box, x, c.cutoff);
  EXPECT_EQ(cells.sorted_pairs(), expected);
  cells.for_each_pair([&](int i, int j, const Eigen::Vector3d& d) {
    EXPECT_LT(i, j);
    EXPECT_LT((d - box.minimum_image(x[j] - x[i])).norm(), 1e-12);
  });
}

INSTANTIATE_TEST_SUITE_P(Boxes, CellListMatchesBruteForce,
                         ::testing::Values(BoxCase{11, 11, 20, false, 1.0}, BoxCase{11, 11, 11, true, 1.0},
                                           BoxCase{2.5, 2.5, 6, false, 1.0},   // 2 cells: offsets alias
                                           BoxCase{3.2, 7, 3.2, true, 1.5},  // 2 cells across x and z
                                           BoxCase{11, 11, 30, false, 1.5}));

TEST(CellList, RejectsBoxTooSmallForUniqueImage) {
  PeriodicBox box;
  box.length = {1.9, 11, 11};
  std::vector<Eigen::Vector3d> x{{0, 0, 0}};
  EXPECT_THROW(CellList(box, x, 1.0), std::logic_error);
}

}  // namespace
}  // namespace oedo
