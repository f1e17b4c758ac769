#pragma once
// The configuration of the system: what changes during a run. Pins are fixed in each sphere's
// body frame; their world position is x_i + a R(q_i) u.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <vector>

#include "oedo/model/bonds.hpp"
#include "oedo/model/box.hpp"

namespace oedo {

/// Rigid, frictionless walls normal to z (piston loading).
struct Walls {
  double bottom = 0.0;
  double top = 0.0;
  double height() const { return top - bottom; }
};

/// Which spheres feel the slab pressure (slab loading), a bitmask per sphere: kSlabBottom, kSlabTop.
using SlabMembership = std::vector<signed char>;
inline constexpr signed char kSlabBottom = 1;
inline constexpr signed char kSlabTop = 2;

struct State {
  PeriodicBox box;
  std::vector<Eigen::Vector3d> position;
  std::vector<Eigen::Quaterniond> orientation;  ///< unit quaternions, body to world
  std::vector<int> aggregate;                   ///< aggregate each sphere came from
  int pins_per_sphere = 0;
  BondList bonds;
  bool has_walls = false;
  Walls walls;
  SlabMembership slab;  ///< empty unless the slab model is used

  int size() const { return static_cast<int>(position.size()); }
  /// Body-frame unit vectors, N * n_t, sphere by sphere. They never change during a run, so every
  /// copy of a state (a Newton trial, a bond pass's) shares them: replace them whole with set_pins.
  const std::vector<Eigen::Vector3d>& pins() const { return *pins_; }
  void set_pins(std::vector<Eigen::Vector3d> pins) {
    pins_ = std::make_shared<const std::vector<Eigen::Vector3d>>(std::move(pins));
  }
  /// The shared pins themselves: two states with the same pointer have the same pins (caches key on it).
  const std::shared_ptr<const std::vector<Eigen::Vector3d>>& shared_pins() const { return pins_; }
  const Eigen::Vector3d& pin(int sphere, int p) const {
    return (*pins_)[static_cast<std::size_t>(sphere) * pins_per_sphere + p];
  }
  /// Centre separation x_j + image L - x_i of sphere i and that periodic image of sphere j.
  Eigen::Vector3d separation(int i, int j, const std::array<int, 3>& image) const {
    Eigen::Vector3d d = position[j] - position[i];
    for (int c = 0; c < 3; ++c)
      if (box.periodic(c)) d[c] += image[c] * box.length[c];
    return d;
  }
  /// Centre separation of a bond's partners.
  Eigen::Vector3d separation(const Bond& b) const { return separation(b.i, b.j, b.image); }
  /// Pin offset from the sphere centre in the world frame, a R u.
  Eigen::Vector3d pin_offset(int sphere, int p, double a) const {
    return a * (orientation[sphere] * pin(sphere, p));
  }

 private:
  std::shared_ptr<const std::vector<Eigen::Vector3d>> pins_ = std::make_shared<const std::vector<Eigen::Vector3d>>();
};

}  // namespace oedo
