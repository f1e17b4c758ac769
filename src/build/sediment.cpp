// Deposition. The fall is computed exactly: for every aggregate sphere and every deposit sphere
// closer laterally than 2a (minimum image), the drop at which they touch; the smallest such drop,
// or the one that puts the lowest sphere on the bottom, wins. A lateral bin grid keeps it O(N).
#include "oedo/build/sediment.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "oedo/build/common.hpp"
#include "oedo/build/rcca.hpp"
#include "oedo/scene/errors.hpp"

namespace oedo {

namespace {

double lateral_image(double d, double L) { return d - L * std::nearbyint(d / L); }

/// Contact graph of an aggregate in its own (unwrapped) frame.
std::vector<std::vector<int>> contacts(const std::vector<Eigen::Vector3d>& x, double contact_distance) {
  const double reach2 = (contact_distance + kOverlapTolerance) * (contact_distance + kOverlapTolerance);
  std::vector<std::vector<int>> adj(x.size());
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::size_t j = i + 1; j < x.size(); ++j)
      if ((x[i] - x[j]).squaredNorm() <= reach2) {
        adj[i].push_back(static_cast<int>(j));
        adj[j].push_back(static_cast<int>(i));
      }
  return adj;
}

bool connected_without(const std::vector<std::vector<int>>& adj, int removed) {
  const int n = static_cast<int>(adj.size());
  if (n <= 2) return true;
  std::vector<char> seen(n, 0);
  seen[removed] = 1;
  const int start = removed == 0 ? 1 : 0;
  std::vector<int> stack{start};
  seen[start] = 1;
  int reached = 1;
  while (!stack.empty()) {
    const int v = stack.back();
    stack.pop_back();
    for (int w : adj[v])
      if (!seen[w]) {
        seen[w] = 1;
        ++reached;
        stack.push_back(w);
      }
  }
  return reached == n - 1;
}

/// Removes spheres one at a time until the aggregate has no self-overlap and at most `limit`
/// spheres. A removed sphere is a leaf of the contact graph (one neighbour), or, if the graph has
/// none (loops only), one whose removal keeps it connected; one in a self-overlap is preferred.
void trim(std::vector<Eigen::Vector3d>& x, int limit, double contact_distance, double Lx, double Ly, Rng& rng,
          int& trimmed, int& cut) {
  for (;;) {
    const std::vector<char> overlap = self_overlapping(x, Lx, Ly);
    const bool overlaps = std::find(overlap.begin(), overlap.end(), 1) != overlap.end();
    if (!overlaps && static_cast<int>(x.size()) <= limit) return;
    const auto adj = contacts(x, contact_distance);
    const int n = static_cast<int>(x.size());
    std::vector<int> candidates;
    for (int i = 0; i < n; ++i)
      if (adj[i].size() == 1) candidates.push_back(i);
    if (candidates.empty())
      for (int i = 0; i < n; ++i)
        if (connected_without(adj, i)) candidates.push_back(i);
    std::vector<int> preferred;
    for (int i : candidates)
      if (overlap[i]) preferred.push_back(i);
    const auto& pool = preferred.empty() ? candidates : preferred;
    // A lone sphere never overlaps its images (L > 2 diameters) and limit >= 1, so pool is never empty.
    if (pool.empty()) throw std::logic_error("sediment: no sphere can be trimmed");
    const int victim = pool[uniform_index(rng, pool.size())];
    x.erase(x.begin() + victim);
    ++(overlaps ? trimmed : cut);
  }
}

/// Deposit spheres binned by lateral position, bins at least 2a wide.
class LateralBins {
 public:
  LateralBins(double Lx, double Ly)
      : Lx_(Lx),
        Ly_(Ly),
        nx_(std::max(1, static_cast<int>(Lx / kSphereDiameter))),
        ny_(std::max(1, static_cast<int>(Ly / kSphereDiameter))),
        bins_(nx_ * ny_) {}

  void add(int index, const Eigen::Vector3d& x) { bins_[bin(x.x(), x.y())].push_back(index); }

  /// Calls f(k) for every deposit sphere k that may lie within 2a laterally of (x, y).
  template <class F>
  void for_near(double x, double y, F&& f) const {
    const int bx = coord(x, Lx_, nx_), by = coord(y, Ly_, ny_);
    // Fewer than three bins along an axis: the 3 offsets would alias, so scan the whole axis.
    const int x0 = nx_ < 3 ? 0 : bx - 1, x1 = nx_ < 3 ? nx_ - 1 : bx + 1;
    const int y0 = ny_ < 3 ? 0 : by - 1, y1 = ny_ < 3 ? ny_ - 1 : by + 1;
    for (int gy = y0; gy <= y1; ++gy)
      for (int gx = x0; gx <= x1; ++gx)
        for (int k : bins_[((gy + ny_) % ny_) * nx_ + (gx + nx_) % nx_]) f(k);
  }

 private:
  static int coord(double v, double L, int n) {
    const double w = v - L * std::floor(v / L);
    return std::clamp(static_cast<int>(w / L * n), 0, n - 1);
  }
  int bin(double x, double y) const { return coord(y, Ly_, ny_) * nx_ + coord(x, Lx_, nx_); }
  double Lx_, Ly_;
  int nx_, ny_;
  std::vector<std::vector<int>> bins_;
};

}  // namespace

std::vector<char> self_overlapping(const std::vector<Eigen::Vector3d>& x, double Lx, double Ly) {
  const double min2 = (kSphereDiameter - kOverlapTolerance) * (kSphereDiameter - kOverlapTolerance);
  std::vector<char> hit(x.size(), 0);
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::size_t j = i + 1; j < x.size(); ++j) {
      const Eigen::Vector3d d = x[j] - x[i];
      const double dx = lateral_image(d.x(), Lx), dy = lateral_image(d.y(), Ly);
      if (dx * dx + dy * dy + d.z() * d.z() < min2) hit[i] = hit[j] = 1;
    }
  return hit;
}

Sediment deposit_sediment(const SedimentSpec& spec, Rng& shapes, Rng& deposition) {
  if (spec.N < 1) throw InputError(fmt::format("system.N = {}: must be >= 1", spec.N));
  for (const auto& [name, L] : {std::pair{"box.Lx", spec.Lx}, std::pair{"box.Ly", spec.Ly}})
    if (!(L > 2.0 * kSphereDiameter && std::isfinite(L)))
      throw InputError(fmt::format("{} = {}: the sediment needs a box wider than 2 diameters", name, L));

  Sediment sed;
  sed.position.reserve(spec.N);
  sed.aggregate.reserve(spec.N);
  LateralBins bins(spec.Lx, spec.Ly);
  double top = -std::numeric_limits<double>::infinity();  // highest deposit centre
  const double D2 = kSphereDiameter * kSphereDiameter;

  while (static_cast<int>(sed.position.size()) < spec.N) {
    std::vector<Eigen::Vector3d> agg = rcca_aggregate(spec.aggregate_size, spec.contact_distance, shapes);
    const Eigen::Matrix3d R = random_rotation(deposition).toRotationMatrix();
    for (auto& p : agg) p = R * p;
    trim(agg, spec.N - static_cast<int>(sed.position.size()), spec.contact_distance, spec.Lx, spec.Ly, deposition,
         sed.trimmed, sed.cut);

    // Above everything: the lowest sphere a full diameter over the highest deposit centre.
    const Eigen::Vector3d lateral(uniform(deposition, 0.0, spec.Lx), uniform(deposition, 0.0, spec.Ly), 0.0);
    double lowest = std::numeric_limits<double>::infinity();
    for (const auto& p : agg) lowest = std::min(lowest, p.z());
    const double start = std::max(top + 2.0 * kSphereDiameter, kSphereRadius + kSphereDiameter);
    for (auto& p : agg) p += lateral + Eigen::Vector3d(0.0, 0.0, start - lowest);

    double drop = std::numeric_limits<double>::infinity();
    for (const auto& p : agg) {
      drop = std::min(drop, p.z() - kSphereRadius);
      bins.for_near(p.x(), p.y(), [&](int k) {
        const Eigen::Vector3d& q = sed.position[k];
        const double dx = lateral_image(p.x() - q.x(), spec.Lx), dy = lateral_image(p.y() - q.y(), spec.Ly);
        const double rho2 = dx * dx + dy * dy;
        if (rho2 < D2) drop = std::min(drop, (p.z() - q.z()) - std::sqrt(D2 - rho2));
      });
    }
    const int id = sed.aggregates++;
    for (auto& p : agg) {
      p.z() -= drop;
      p.x() -= spec.Lx * std::floor(p.x() / spec.Lx);
      p.y() -= spec.Ly * std::floor(p.y() / spec.Ly);
      bins.add(static_cast<int>(sed.position.size()), p);
      sed.position.push_back(p);
      sed.aggregate.push_back(id);
      top = std::max(top, p.z());
    }
  }
  return sed;
}

}  // namespace oedo
