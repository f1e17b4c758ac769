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

/// PeriodicBox::minimum_image for the many separations of a loop over pairs: the reciprocal lengths
/// once, and a rounding the compiler inlines (std::nearbyint is a libm call on baseline x86-64;
/// with the three divisions, 4 % of an L-BFGS run on frictionless spheres). The image chosen
/// differs from minimum_image's only where d / L lies within an ulp of a half-integer: at half a
/// period, far out of any contact's reach, or beyond 10^15 periods, where d / L has no fraction left.
class MinimumImage {
 public:
  explicit MinimumImage(const PeriodicBox& box) {
    for (int c = 0; c < 3; ++c) {
      periodic_[c] = box.periodic(c);
      length_[c] = periodic_[c] ? box.length[c] : 0.0;  // 0: shifted() adds nothing along the axis
      inverse_[c] = periodic_[c] ? 1.0 / box.length[c] : 0.0;
    }
  }
  /// Component by component in registers: a loop over d's entries kept d in memory, and reading
  /// it back whole after three 8-byte stores defeated store forwarding (16 % of the candidate loop
  /// of an L-BFGS run on frictionless spheres sat on that load, `perf annotate`).
  Eigen::Vector3d operator()(const Eigen::Vector3d& d) const {
    return Eigen::Vector3d(shortest(d.x(), 0), shortest(d.y(), 1), shortest(d.z(), 2));
  }

  /// The image n with operator()(d) = d + L n (0 along an axis that is not periodic), as a
  /// double per axis: each one an integer.
  Eigen::Vector3d image_of(const Eigen::Vector3d& d) const {
    Eigen::Vector3d n;
    for (int c = 0; c < 3; ++c) n[c] = periodic_[c] ? -nearest_integer(d[c] * inverse_[c]) : 0.0;
    return n;
  }
  /// d + L n for a known image n: operator()'s arithmetic without its rounding, so equal to it bit
  /// for bit wherever n = image_of(d) (up to the sign of an exactly zero component).
  Eigen::Vector3d shifted(const Eigen::Vector3d& d, double nx, double ny, double nz) const {
    return Eigen::Vector3d(d.x() + length_[0] * nx, d.y() + length_[1] * ny, d.z() + length_[2] * nz);
  }

 private:
  double shortest(double v, int c) const {
    return periodic_[c] ? v - length_[c] * nearest_integer(v * inverse_[c]) : v;
  }
  /// std::nearbyint in the default rounding mode (ties to even, the sign of zero kept).
  static double nearest_integer(double x) {
    constexpr double kTwo52 = 4503599627370496.0;  // from here on every double is an integer
    if (!(std::abs(x) < kTwo52)) return x;
    const double shift = 1.5 * kTwo52;
    return std::copysign((x + shift) - shift, x);
  }
  std::array<bool, 3> periodic_{};
  std::array<double, 3> length_{}, inverse_{};
};

}  // namespace oedo
