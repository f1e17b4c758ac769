#pragma once
// The soft-core law of an overlap delta (pair: 2a - r; wall: a - distance), paper Sec. II D:
// k_c delta^2 / 2 for delta > 0. With the hard limit on, a barrier keeps delta < delta_max:
//   B(s) = -k_c (s - s0)^2 ln(s / s0),  s = delta_max - delta,  s0 = delta_max - onset,
// zero with its first two derivatives at s = s0 (so the law stays C2) and infinite at the limit.
#include <cmath>
#include <limits>

#include "oedo/model/model.hpp"

namespace oedo {

struct ScalarLaw {
  double value = 0.0, d1 = 0.0, d2 = 0.0;  ///< psi, dpsi/ddelta, d2psi/ddelta2
};

/// The hard-limit barrier alone (zero below the onset or without the limit; value +inf at or
/// past the limit, derivatives then unused).
inline ScalarLaw barrier_law(double delta, const Model& m) {
  ScalarLaw out;
  if (!m.hard_limit || delta <= m.barrier_onset) return out;
  const double s = m.delta_max - delta;
  if (s <= 0.0) {
    out.value = std::numeric_limits<double>::infinity();
    return out;
  }
  const double s0 = m.delta_max - m.barrier_onset;
  const double t = s - s0, log_ratio = std::log(s / s0);
  // d/ddelta = -d/ds.
  out.value = -m.k_c * t * t * log_ratio;
  out.d1 = m.k_c * (2.0 * t * log_ratio + t * t / s);
  out.d2 = -m.k_c * (2.0 * log_ratio + 4.0 * t / s - t * t / (s * s));
  return out;
}

inline ScalarLaw core_law(double delta, const Model& m) {
  ScalarLaw out;
  if (delta <= 0.0) return out;
  const ScalarLaw barrier = barrier_law(delta, m);
  out.value = 0.5 * m.k_c * delta * delta + barrier.value;
  out.d1 = m.k_c * delta + barrier.d1;
  out.d2 = m.k_c + barrier.d2;
  return out;
}

}  // namespace oedo
