// RSA of spheres: uniform trial centres, kept if they overlap nothing. A grid of cells at least
// one diameter wide means a trial looks at 27 cells; the trial count is bounded.
#include "oedo/build/random_packing.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "oedo/build/common.hpp"
#include "oedo/scene/errors.hpp"

namespace oedo {

double height_for_volume_fraction(int N, double Lx, double Ly, double phi) {
  return N * (std::numbers::pi / 6.0) * kSphereDiameter * kSphereDiameter * kSphereDiameter / (Lx * Ly * phi);
}

long long random_packing_trial_budget(int N) { return 100000 + 2000LL * N; }

std::vector<Eigen::Vector3d> random_packing(int N, const PeriodicBox& box, Rng& rng) {
  if (N < 0) throw InputError(fmt::format("system.N = {}: must be >= 0", N));
  const double volume = box.length.x() * box.length.y() * box.length.z();
  const double phi = N * (std::numbers::pi / 6.0) / volume;
  std::array<double, 3> lo{}, extent{};
  for (int c = 0; c < 3; ++c) {
    const bool periodic = box.periodic(c);
    // Along a hard axis the centres keep a radius from each end.
    lo[c] = periodic ? 0.0 : kSphereRadius;
    extent[c] = periodic ? box.length[c] : box.length[c] - kSphereDiameter;
    if (!(extent[c] > 0.0) || (periodic && box.length[c] <= 2.0 * kSphereDiameter))
      throw InputError(
          fmt::format("initial.kind = random: box length {} along axis {} is too small for spheres of diameter 1",
                      box.length[c], "xyz"[c]));
  }

  std::array<int, 3> n{};
  for (int c = 0; c < 3; ++c) n[c] = static_cast<int>(std::clamp(std::floor(extent[c] / kSphereDiameter), 1.0, 512.0));
  auto cell_coord = [&](int c, double v) {
    return std::clamp(static_cast<int>((v - lo[c]) / extent[c] * n[c]), 0, n[c] - 1);
  };
  std::vector<int> head(static_cast<std::size_t>(n[0]) * n[1] * n[2], -1), next;
  next.reserve(N);
  std::vector<Eigen::Vector3d> x;
  x.reserve(N);
  const double min2 = (kSphereDiameter - kOverlapTolerance) * (kSphereDiameter - kOverlapTolerance);

  const long long budget = random_packing_trial_budget(N);
  for (long long trial = 0; static_cast<int>(x.size()) < N; ++trial) {
    if (trial >= budget)
      throw InputError(
          fmt::format("initial.phi = {:.4g}: random sequential addition placed only {} of {} spheres in {} "
                      "trials (it jams near phi = 0.38 and slows well before). Use a smaller initial.phi, "
                      "or start from a sediment and compress it.",
                      phi, x.size(), N, budget));
    Eigen::Vector3d p;
    for (int c = 0; c < 3; ++c) p[c] = lo[c] + extent[c] * uniform01(rng);
    std::array<int, 3> g{};
    for (int c = 0; c < 3; ++c) g[c] = cell_coord(c, p[c]);
    bool free = true;
    for (int dz = -1; free && dz <= 1; ++dz)
      for (int dy = -1; free && dy <= 1; ++dy)
        for (int dx = -1; free && dx <= 1; ++dx) {
          std::array<int, 3> h{g[0] + dx, g[1] + dy, g[2] + dz};
          bool inside = true;
          for (int c = 0; c < 3; ++c) {
            // Fewer than 3 cells: offsets alias; visiting a cell twice is harmless here.
            if (box.periodic(c))
              h[c] = (h[c] % n[c] + n[c]) % n[c];
            else if (h[c] < 0 || h[c] >= n[c])
              inside = false;
          }
          if (!inside) continue;
          for (int k = head[(static_cast<std::size_t>(h[2]) * n[1] + h[1]) * n[0] + h[0]]; k >= 0; k = next[k])
            if (box.minimum_image(x[k] - p).squaredNorm() < min2) {
              free = false;
              break;
            }
        }
    if (!free) continue;
    const std::size_t cell = (static_cast<std::size_t>(g[2]) * n[1] + g[1]) * n[0] + g[0];
    next.push_back(head[cell]);
    head[cell] = static_cast<int>(x.size());
    x.push_back(p);
  }
  return x;
}

}  // namespace oedo
