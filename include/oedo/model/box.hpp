#pragma once
// The simulation cell: periodic in x and y always, in z only for the bulk model.
#include <Eigen/Core>
#include <array>
#include <cmath>

namespace oedo {

struct PeriodicBox {
  Eigen::Vector3d length{11.0, 11.0, 0.0};  ///< L_x, L_y, L_z (L_z used only when periodic)
  bool periodic_z = false;

  bool periodic(int axis) const { return axis < 2 || periodic_z; }

  /// The shortest periodic image of a separation vector.
  Eigen::Vector3d minimum_image(Eigen::Vector3d d) const {
    for (int c = 0; c < 3; ++c)
      if (periodic(c)) d[c] -= length[c] * std::nearbyint(d[c] / length[c]);
    return d;
  }

  /// The image shift n with d + n L the minimum image of d (what a new bond holds for life).
  std::array<int, 3> image_of(const Eigen::Vector3d& d) const {
    std::array<int, 3> n{0, 0, 0};
    for (int c = 0; c < 3; ++c)
      if (periodic(c)) n[c] = -static_cast<int>(std::nearbyint(d[c] / length[c]));
    return n;
  }

  /// A position folded into the primary cell [0, L) along periodic axes.
  Eigen::Vector3d wrap(Eigen::Vector3d x) const {
    for (int c = 0; c < 3; ++c)
      if (periodic(c)) x[c] -= length[c] * std::floor(x[c] / length[c]);
    return x;
  }

  double area() const { return length.x() * length.y(); }
};

}  // namespace oedo
