#pragma once
// Candidate core contacts kept across the evaluations of one minimization (a Verlet list): every
// pair within 2a + skin of a reference configuration. It stays valid while no other pair can have
// come within 2a: while s_min (2a + skin) - (u_1 + u_2) >= 2a, with s_min the smallest box stretch
// since the reference (the box strain scales positions affinely) and u_1, u_2 the two largest sphere
// displacements beyond that affine motion. A cell list per evaluation cost more than the contacts themselves.
#include <array>
#include <vector>

#include "oedo/model/state.hpp"

namespace oedo {

/// A candidate pair (i < j) and the periodic image of j it was found at: x_j - x_i + L n is the
/// pair's separation (MinimumImage::shifted). While the list covers a state, n stays the nearest
/// image of every pair that can touch, so an evaluation adds L n where it would round: the same
/// bits, and the rounding had been 60 % of the candidate loop on frictionless spheres. n is kept
/// in doubles: as int16 its conversions cost 10 % of a frictionless evaluation (bench_kernels).
struct CandidatePair {
  int i, j;
  std::array<double, 3> image;

  Eigen::Vector3d separation(const MinimumImage& periods, const Eigen::Vector3d* x) const {
    return periods.shifted(x[j] - x[i], image[0], image[1], image[2]);
  }
};

class ContactList {
 public:
  /// contact = 2a; skin > 0 (shrunk for a box too small to hold contact + skin twice).
  ContactList(double contact, double skin) : contact_(contact), skin_(skin) {}

  /// Candidate pairs (i < j) for `state`, rebuilt first when the list no longer covers it. Sorted,
  /// so the pairs within contact are visited in an order set by the positions alone, whatever the
  /// reference was: an evaluation stays a pure function of the configuration.
  const std::vector<CandidatePair>& candidates(const State& state);

  int rebuilds() const { return rebuilds_; }

 private:
  bool covers(const State& state) const;
  void rebuild(const State& state);

  double contact_, skin_;
  double built_skin_ = 0.0;
  PeriodicBox reference_box_;
  std::vector<Eigen::Vector3d> reference_;
  std::vector<CandidatePair> pairs_;
  int rebuilds_ = 0;
};

}  // namespace oedo
