// Fixed small bodies; only the placement convention (lateral centre, lowest centres at z = a)
// is a choice.
#include "oedo/build/lattices.hpp"

#include <fmt/format.h>

#include <cmath>

#include "oedo/build/common.hpp"
#include "oedo/scene/errors.hpp"

namespace oedo {

namespace {

/// Corners of an equilateral triangle of side s centred on (cx, cy), at height z.
std::vector<Eigen::Vector3d> triangle(double cx, double cy, double z, double s) {
  const double r = s / std::sqrt(3.0);  // circumradius
  const double h = s / 2.0;
  return {{cx, cy + r, z}, {cx - h, cy - r / 2.0, z}, {cx + h, cy - r / 2.0, z}};
}

}  // namespace

std::vector<Eigen::Vector3d> two_spheres(double Lx, double Ly, double spacing) {
  return {{Lx / 2.0, Ly / 2.0, kSphereRadius}, {Lx / 2.0, Ly / 2.0, kSphereRadius + spacing}};
}

std::vector<Eigen::Vector3d> tetrahedron(double Lx, double Ly, double spacing) {
  auto x = triangle(Lx / 2.0, Ly / 2.0, kSphereRadius, spacing);
  x.emplace_back(Lx / 2.0, Ly / 2.0, kSphereRadius + spacing * std::sqrt(2.0 / 3.0));
  return x;
}

std::vector<Eigen::Vector3d> triangular_column(int layers, int missing, double Lx, double Ly, double spacing) {
  if (layers < 1) throw InputError(fmt::format("initial.column_layers = {}: must be >= 1", layers));
  if (missing < -1 || missing >= 3 * layers)
    throw InputError(
        fmt::format("initial.column_missing = {}: must be -1 (none) or a sphere index in [0, {}) "
                    "(3 * layer + corner)",
                    missing, 3 * layers));
  std::vector<Eigen::Vector3d> x;
  x.reserve(3 * layers);
  for (int l = 0; l < layers; ++l)
    for (const auto& p : triangle(Lx / 2.0, Ly / 2.0, kSphereRadius + l * spacing, spacing)) x.push_back(p);
  if (missing >= 0) x.erase(x.begin() + missing);
  return x;
}

}  // namespace oedo
