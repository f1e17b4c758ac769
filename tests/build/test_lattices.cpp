// Lattices of paper Sec. IV A: each has exactly the contacts it should (none overlapping), sits
// laterally in the middle of the box, and has its lowest centres at z = a.
#include <gtest/gtest.h>

#include <cmath>

#include "oedo/build/lattices.hpp"
#include "oedo/scene/errors.hpp"

namespace oedo {
namespace {

/// Pairs at centre distance 1 (contacts) and pairs closer than 1 (overlaps).
std::pair<int, int> contacts_and_overlaps(const std::vector<Eigen::Vector3d>& x) {
  int contacts = 0, overlaps = 0;
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::size_t j = i + 1; j < x.size(); ++j) {
      const double r = (x[i] - x[j]).norm();
      if (std::abs(r - 1.0) < 1e-12)
        ++contacts;
      else if (r < 1.0)
        ++overlaps;
    }
  return {contacts, overlaps};
}

double lowest(const std::vector<Eigen::Vector3d>& x) {
  double z = INFINITY;
  for (const auto& p : x) z = std::min(z, p.z());
  return z;
}

Eigen::Vector3d centroid(const std::vector<Eigen::Vector3d>& x) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : x) c += p / static_cast<double>(x.size());
  return c;
}

TEST(Lattices, TwoSpheresTouchAlongZ) {
  const auto x = two_spheres(11.0, 9.0);
  ASSERT_EQ(x.size(), 2u);
  EXPECT_NEAR((x[1] - x[0] - Eigen::Vector3d(0, 0, 1)).norm(), 0.0, 1e-15);
  EXPECT_DOUBLE_EQ(lowest(x), 0.5);
  EXPECT_DOUBLE_EQ(x[0].x(), 5.5);
  EXPECT_DOUBLE_EQ(x[0].y(), 4.5);
}

TEST(Lattices, TetrahedronIsRegularWithAFaceOnTheBottom) {
  const auto x = tetrahedron(11.0, 11.0);
  ASSERT_EQ(x.size(), 4u);
  EXPECT_EQ(contacts_and_overlaps(x), std::make_pair(6, 0));
  for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(x[k].z(), 0.5);
  EXPECT_GT(x[3].z(), 1.0);
  const Eigen::Vector3d c = centroid(x);
  EXPECT_NEAR(c.x(), 5.5, 1e-12);
  EXPECT_NEAR(c.y(), 5.5, 1e-12);
}

TEST(Lattices, ColumnHasTrianglesStackedDirectly) {
  const int layers = 8;
  const auto x = triangular_column(layers, -1, 11.0, 11.0);
  ASSERT_EQ(static_cast<int>(x.size()), 3 * layers);
  // 3 in each triangle, 3 between each pair of adjacent layers; the diagonals are at sqrt 2.
  EXPECT_EQ(contacts_and_overlaps(x), std::make_pair(3 * layers + 3 * (layers - 1), 0));
  for (int l = 0; l < layers; ++l)
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(x[3 * l + k].z(), 0.5 + l, 1e-12);
      if (l > 0) {
        EXPECT_NEAR((x[3 * l + k] - x[3 * (l - 1) + k] - Eigen::Vector3d(0, 0, 1)).norm(), 0.0, 1e-12);
      }
    }
  const Eigen::Vector3d c = centroid(x);
  EXPECT_NEAR(c.x(), 5.5, 1e-12);
  EXPECT_NEAR(c.y(), 5.5, 1e-12);
}

TEST(Lattices, ColumnWithAMissingSphere) {
  const int layers = 5;
  const int missing = 3 * 2 + 1;  // middle layer, corner 1: 2 in-layer + 2 vertical contacts
  const auto full = triangular_column(layers, -1, 11.0, 11.0);
  const auto x = triangular_column(layers, missing, 11.0, 11.0);
  ASSERT_EQ(static_cast<int>(x.size()), 3 * layers - 1);
  EXPECT_EQ(contacts_and_overlaps(x).first, contacts_and_overlaps(full).first - 4);
  for (const auto& p : x) EXPECT_GT((p - full[missing]).norm(), 0.5);
}

TEST(Lattices, BadColumnThrows) {
  EXPECT_THROW(triangular_column(0, -1, 11.0, 11.0), InputError);
  EXPECT_THROW(triangular_column(2, 6, 11.0, 11.0), InputError);
  EXPECT_THROW(triangular_column(2, -2, 11.0, 11.0), InputError);
}

}  // namespace
}  // namespace oedo
