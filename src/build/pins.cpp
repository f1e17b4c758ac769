// Random sequential addition on the unit sphere, exact in distribution but fast near jamming.
// Trials are drawn uniformly from the live cells of a cube map: a cell dies as soon as one placed
// pin excludes all of it, so no trial is spent where none could succeed. Candidates are checked
// against the pins in the 27 coarse cells (at least one exclusion chord wide) around them.
#include "oedo/build/pins.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "oedo/scene/errors.hpp"

namespace oedo {

std::int64_t pin_trial_budget(int n_t) { return 20000 + 2000 * static_cast<std::int64_t>(n_t); }

namespace {

/// Face f has major axis f/2, sign + for even f; (s, t) in [-1, 1]^2 are gnomonic coordinates,
/// so cell edges are great circles and a cell is the convex cone spanned by its 4 corners.
Eigen::Vector3d cube_point(int face, double s, double t) {
  const int axis = face / 2;
  Eigen::Vector3d v;
  v[axis] = (face % 2 == 0) ? 1.0 : -1.0;
  v[(axis + 1) % 3] = s;
  v[(axis + 2) % 3] = t;
  return v;
}

}  // namespace

PinSampler::PinSampler(int n_t, double theta_min) : n_t_(n_t), theta_min_(theta_min) {
  if (n_t < 0) throw InputError(fmt::format("system.n_t = {}: must be >= 0", n_t));
  if (!(theta_min >= 0.0 && theta_min < std::numbers::pi))
    throw InputError(fmt::format("system.theta_min = {}: must be in [0, pi)", theta_min));
  cos_min_ = std::cos(theta_min);  // trial u is excluded by pin p iff p.u >= cos_min
  const double chord = 2.0 * std::sin(theta_min / 2.0);
  // Coarse cells at least one chord wide (margin for rounding): only the 27 around a point can
  // hold a pin that excludes it.
  n_ = static_cast<int>(std::clamp(std::floor(2.0 / (chord * (1.0 + 1e-9))), 1.0, 64.0));
  // Cube-map cells about theta_min / 2 wide (finer cells kill more surface but cost more to scan;
  // this is the measured optimum at theta_min = 0.2). A cell can only be seen to be excluded when the
  // excluded cone is convex (theta_min <= pi/2): then it holds the cell iff it holds the corners.
  m_ = static_cast<int>(std::clamp(std::ceil(4.0 / theta_min), 4.0, 128.0));
  can_drop_ = cos_min_ > 0.0;

  const double h = 2.0 / m_;
  corner_.reserve(6 * static_cast<std::size_t>(m_ + 1) * (m_ + 1));
  for (int f = 0; f < 6; ++f)
    for (int j = 0; j <= m_; ++j)
      for (int i = 0; i <= m_; ++i) corner_.push_back(cube_point(f, -1.0 + h * i, -1.0 + h * j).normalized());

  auto coarse = [&](const Eigen::Vector3d& u) {
    std::array<int, 3> g{};
    for (int c = 0; c < 3; ++c) g[c] = std::clamp(static_cast<int>((u[c] + 1.0) * (n_ / 2.0)), 0, n_ - 1);
    return (g[2] * n_ + g[1]) * n_ + g[0];
  };
  // Cube-map cells grouped by the coarse cell of their centre, contiguous, centres alongside:
  // placing a pin scans these once per neighbouring coarse cell.
  const int cells = 6 * m_ * m_;
  const std::size_t n_coarse = static_cast<std::size_t>(n_) * n_ * n_;
  std::vector<int> bin(cells);
  face_start_.assign(n_coarse + 1, 0);
  if (can_drop_)
    for (int c = 0; c < cells; ++c) {
      const int f = c / (m_ * m_), j = (c / m_) % m_, i = c % m_;
      bin[c] = coarse(cube_point(f, -1.0 + h * (i + 0.5), -1.0 + h * (j + 0.5)).normalized());
      ++face_start_[bin[c] + 1];
    }
  for (std::size_t g = 0; g < n_coarse; ++g) face_start_[g + 1] += face_start_[g];
  face_cell_.resize(face_start_.back());
  face_centre_.resize(face_start_.back());
  std::vector<int> fill(face_start_.begin(), face_start_.end() - 1);
  if (can_drop_)
    for (int c = 0; c < cells; ++c) {
      const int f = c / (m_ * m_), j = (c / m_) % m_, i = c % m_;
      face_cell_[fill[bin[c]]] = c;
      face_centre_[fill[bin[c]]++] = cube_point(f, -1.0 + h * (i + 0.5), -1.0 + h * (j + 0.5)).normalized();
    }
  pin_head_.assign(n_coarse, -1);
  live_.reserve(cells);
  live_slot_.resize(cells);
}

std::vector<Eigen::Vector3d> PinSampler::sample(Rng& rng) {
  const int n = n_, m = m_;
  const double h = 2.0 / m;
  auto coarse_coord = [&](double u) { return std::clamp(static_cast<int>((u + 1.0) * (n / 2.0)), 0, n - 1); };
  auto corner = [&](int f, int i, int j) -> const Eigen::Vector3d& {
    return corner_[(static_cast<std::size_t>(f) * (m + 1) + j) * (m + 1) + i];
  };

  std::fill(pin_head_.begin(), pin_head_.end(), -1);
  pin_next_.clear();
  live_.clear();
  for (int c = 0; c < 6 * m * m; ++c) {
    live_slot_[c] = c;
    live_.push_back(c);
  }

  std::vector<Eigen::Vector3d> pins;
  pins.reserve(n_t_);
  const std::int64_t budget = pin_trial_budget(n_t_);
  for (std::int64_t trial = 0; static_cast<int>(pins.size()) < n_t_; ++trial) {
    if (trial >= budget || live_.empty())
      throw InputError(
          fmt::format("system.n_t = {} pins with system.theta_min = {} rad could not be placed: "
                      "only {} fitted ({}; random sequential addition jams near n_t ~ 8.8 / theta_min^2). "
                      "Use fewer pins or a smaller theta_min.",
                      n_t_, theta_min_, pins.size(),
                      live_.empty() ? "no free surface left" : fmt::format("{} random trials", trial)));

    // Uniform on the sphere restricted to the live cells: a uniform live cell (all have the same
    // gnomonic area), a uniform gnomonic point in it, kept with probability
    // dA / (ds dt) = (1 + s^2 + t^2)^(-3/2) <= 1.
    const int cell = live_[uniform_index(rng, live_.size())];
    const int f = cell / (m * m), j = (cell / m) % m, i = cell % m;
    const double s = -1.0 + h * (i + uniform01(rng));
    const double t = -1.0 + h * (j + uniform01(rng));
    const double w = 1.0 + s * s + t * t;
    const double r = uniform01(rng);
    if (r * r * w * w * w >= 1.0) continue;
    const Eigen::Vector3d u = cube_point(f, s, t).normalized();

    const int cx = coarse_coord(u.x()), cy = coarse_coord(u.y()), cz = coarse_coord(u.z());
    const int x0 = std::max(cx - 1, 0), x1 = std::min(cx + 1, n - 1);
    const int y0 = std::max(cy - 1, 0), y1 = std::min(cy + 1, n - 1);
    const int z0 = std::max(cz - 1, 0), z1 = std::min(cz + 1, n - 1);
    bool free = true;
    for (int gz = z0; free && gz <= z1; ++gz)
      for (int gy = y0; free && gy <= y1; ++gy)
        for (int gx = x0; free && gx <= x1; ++gx)
          for (int p = pin_head_[(gz * n + gy) * n + gx]; p >= 0; p = pin_next_[p])
            if (pins[p].dot(u) >= cos_min_) {
              free = false;
              break;
            }
    if (!free) continue;

    const int g = (cz * n + cy) * n + cx;
    pin_next_.push_back(pin_head_[g]);
    pin_head_[g] = static_cast<int>(pins.size());
    pins.push_back(u);
    if (!can_drop_) continue;
    // Kill every live cell the new pin excludes entirely. Such a cell's centre is within
    // theta_min of the pin, hence in the 27 coarse cells. The margin keeps rounding from killing
    // a cell that still has an admissible point.
    const double cut = cos_min_ + 1e-12;
    for (int gz = z0; gz <= z1; ++gz)
      for (int gy = y0; gy <= y1; ++gy)
        for (int gx = x0; gx <= x1; ++gx)
          for (int k = face_start_[(gz * n + gy) * n + gx], end = face_start_[(gz * n + gy) * n + gx + 1]; k < end;
               ++k) {
            // A cell inside the cap has its centre inside it too (the cap is convex).
            if (u.dot(face_centre_[k]) < cut) continue;
            const int c = face_cell_[k];
            if (live_slot_[c] < 0) continue;
            const int cf = c / (m * m), cj = (c / m) % m, ci = c % m;
            if (u.dot(corner(cf, ci, cj)) < cut || u.dot(corner(cf, ci + 1, cj)) < cut ||
                u.dot(corner(cf, ci, cj + 1)) < cut || u.dot(corner(cf, ci + 1, cj + 1)) < cut)
              continue;
            const int slot = live_slot_[c];
            live_[slot] = live_.back();
            live_slot_[live_[slot]] = slot;
            live_.pop_back();
            live_slot_[c] = -1;
          }
  }
  return pins;
}

bool PinSampler::live(const Eigen::Vector3d& u) const {
  int axis = 0;
  for (int c = 1; c < 3; ++c)
    if (std::abs(u[c]) > std::abs(u[axis])) axis = c;
  const int face = 2 * axis + (u[axis] < 0.0 ? 1 : 0);
  const double s = u[(axis + 1) % 3] / std::abs(u[axis]), t = u[(axis + 2) % 3] / std::abs(u[axis]);
  auto index = [&](double v) { return std::clamp(static_cast<int>((v + 1.0) * (m_ / 2.0)), 0, m_ - 1); };
  return live_slot_[(face * m_ + index(t)) * m_ + index(s)] >= 0;
}

std::vector<Eigen::Vector3d> place_pins(int n_t, double theta_min, Rng& rng) {
  return PinSampler(n_t, theta_min).sample(rng);
}

}  // namespace oedo
