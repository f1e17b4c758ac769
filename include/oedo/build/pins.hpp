#pragma once
// Pins of one sphere (paper Sec. II A): n_t body-frame unit vectors by random sequential addition,
// each pair more than theta_min apart in angle. The distribution is exactly that of naive RSA;
// grids make each trial O(1) and discard surface that no trial can use. The number of trials is
// bounded, and running out throws InputError.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "oedo/build/rng.hpp"

namespace oedo {

/// Trials allowed for one sphere: 20000 + 2000 n_t. The sampler draws only from surface not yet
/// ruled out, so n_t = 200, theta_min = 0.2 (90% of the RSA jamming count) takes about 2600
/// (plain RSA: about 12000).
std::int64_t pin_trial_budget(int n_t);

/// Reusable pin generator for one (n_t, theta_min): builds its grids once, then fills sphere
/// after sphere. Not thread-safe; use one per thread.
class PinSampler {
 public:
  /// Throws InputError for n_t < 0 or theta_min outside [0, pi).
  PinSampler(int n_t, double theta_min);

  /// n_t unit vectors, every pair at an angle > theta_min. Throws InputError naming
  /// system.n_t and system.theta_min if the trial budget runs out.
  std::vector<Eigen::Vector3d> sample(Rng& rng);

  /// Whether direction u (unit) lies in a cell the last sample() could still have drawn from.
  /// Every direction more than theta_min from all its pins must: this is what makes the
  /// accelerated sampler exact, and what its test checks.
  bool live(const Eigen::Vector3d& u) const;

 private:
  int n_t_;
  double theta_min_, cos_min_;
  int n_;  ///< coarse grid cells per axis over [-1, 1]^3
  int m_;  ///< cube-map cells per face edge
  bool can_drop_;
  std::vector<Eigen::Vector3d> corner_;       ///< cube-map cell corners, normalized, (m+1)^2 per face
  std::vector<int> face_start_;               ///< per coarse cell, first index into face_cell_
  std::vector<int> face_cell_;                ///< cube-map cells sorted by the coarse cell of their centre
  std::vector<Eigen::Vector3d> face_centre_;  ///< their centres, normalized
  // Per-sphere scratch, reset by sample().
  std::vector<int> pin_head_, pin_next_;
  std::vector<int> live_, live_slot_;  ///< live cube-map cells; slot of each cell, -1 if dropped
};

/// One sphere's pins; builds a PinSampler each call (use PinSampler directly for many spheres).
std::vector<Eigen::Vector3d> place_pins(int n_t, double theta_min, Rng& rng);

}  // namespace oedo
