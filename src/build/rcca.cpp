// Hierarchical RCCA. A join is retried from scratch (new rotation, spheres, direction) until the
// placed cluster overlaps nothing, which samples the contact configurations uniformly.
#include "oedo/build/rcca.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "oedo/build/common.hpp"
#include "oedo/scene/errors.hpp"

namespace oedo {

namespace {

void centre_on_mass(std::vector<Eigen::Vector3d>& x) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : x) c += p;
  c /= static_cast<double>(x.size());
  for (auto& p : x) p -= c;
}

std::vector<Eigen::Vector3d> join(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b,
                                  double contact_distance, Rng& rng) {
  const double min2 = (kSphereDiameter - kOverlapTolerance) * (kSphereDiameter - kOverlapTolerance);
  std::vector<Eigen::Vector3d> placed(b.size());
  // Contact configurations never run out (the two clusters can always touch end to end), so a
  // failure here is a bug, not an input problem.
  for (int attempt = 0; attempt < 1000000; ++attempt) {
    const Eigen::Matrix3d R = random_rotation(rng).toRotationMatrix();
    const auto i = uniform_index(rng, a.size());
    const auto j = uniform_index(rng, b.size());
    const Eigen::Vector3d n = random_unit_vector(rng);
    const Eigen::Vector3d shift = a[i] + contact_distance * n - R * b[j];
    bool clear = true;
    for (std::size_t q = 0; clear && q < b.size(); ++q) {
      placed[q] = R * b[q] + shift;
      for (const auto& p : a)
        if ((p - placed[q]).squaredNorm() < min2) {
          clear = false;
          break;
        }
    }
    if (!clear) continue;
    std::vector<Eigen::Vector3d> joined(a);
    joined.insert(joined.end(), placed.begin(), placed.end());
    centre_on_mass(joined);
    return joined;
  }
  throw std::logic_error("rcca: no overlap-free contact found in 10^6 attempts");
}

}  // namespace

std::vector<Eigen::Vector3d> rcca_aggregate(int N_a, double contact_distance, Rng& rng) {
  if (N_a < 1) throw InputError(fmt::format("initial.N_a = {}: must be >= 1", N_a));
  if (!(contact_distance >= kSphereDiameter && std::isfinite(contact_distance)))
    throw InputError(fmt::format("initial.g_c = {}: the contact distance 2a + g_c must be >= 2a (g_c >= 0)",
                                 contact_distance - kSphereDiameter));
  std::vector<std::vector<Eigen::Vector3d>> level(N_a, std::vector<Eigen::Vector3d>{Eigen::Vector3d::Zero()});
  while (level.size() > 1) {
    std::vector<std::vector<Eigen::Vector3d>> next;
    next.reserve((level.size() + 1) / 2);
    for (std::size_t k = 0; k + 1 < level.size(); k += 2)
      next.push_back(join(level[k], level[k + 1], contact_distance, rng));
    if (level.size() % 2 == 1) next.push_back(std::move(level.back()));
    level = std::move(next);
  }
  return level.front();
}

double radius_of_gyration(const std::vector<Eigen::Vector3d>& x) {
  if (x.empty()) return 0.0;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : x) c += p;
  c /= static_cast<double>(x.size());
  double s = 0.0;
  for (const auto& p : x) s += (p - c).squaredNorm();
  return std::sqrt(s / static_cast<double>(x.size()));
}

}  // namespace oedo
