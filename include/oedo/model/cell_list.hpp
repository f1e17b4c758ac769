#pragma once
// Neighbour search by cell lists: all sphere pairs closer than a cutoff in O(N) time.
// Periodic axes wrap; the non-periodic z axis spans the extent of the positions.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "oedo/model/box.hpp"

namespace oedo {

class CellList {
 public:
  /// Requires every periodic box length to exceed 2 * cutoff (a unique minimum image).
  CellList(const PeriodicBox& box, const std::vector<Eigen::Vector3d>& positions, double cutoff);

  /// Calls f(i, j, d) once for each pair i < j with |d| < cutoff, d the minimum image of x_j - x_i.
  /// The order is a deterministic function of the positions.
  template <class F>
  void for_each_pair(F&& f) const {
    const double cut2 = cutoff_ * cutoff_;
    const MinimumImage image(box_);  // PeriodicBox::minimum_image divides and calls libm per pair
    for (std::size_t o = 0; o < occupied_.size(); ++o) {
      const int c = occupied_[o];
      for (int k = neighbour_start_[o]; k < neighbour_start_[o + 1]; ++k) {
        const int nb = neighbours_[k];
        if (nb < c) continue;
        const Eigen::Vector3d& shift = shift_[neighbour_shift_[k]];
        for (int a = start_[c]; a < start_[c + 1]; ++a) {
          const int i = sorted_[a];
          const Eigen::Vector3d wi = packed_[a] - shift;
          for (int b = (nb == c ? a + 1 : start_[nb]); b < start_[nb + 1]; ++b) {
            // The screen: most pairs of neighbouring cells are out of reach, and the wrapped
            // positions tell without a rounding per pair; the pairs it keeps are tested exactly.
            if (screened_ && (packed_[b] - wi).squaredNorm() >= screen2_) continue;
            int u = i, v = sorted_[b];
            Eigen::Vector3d d = image((*positions_)[v] - (*positions_)[u]);
            if (d.squaredNorm() >= cut2) continue;
            if (u > v) {
              std::swap(u, v);
              d = -d;
            }
            f(u, v, d);
          }
        }
      }
    }
  }

  /// All pairs as (i, j) with i < j, sorted: a stable order independent of the cell layout.
  std::vector<std::pair<int, int>> sorted_pairs() const;

 private:
  PeriodicBox box_;
  const std::vector<Eigen::Vector3d>* positions_;
  double cutoff_;
  int n_cells_ = 0;
  std::vector<int> start_;                    ///< first sorted index of each cell, size n_cells + 1
  std::vector<int> sorted_;                   ///< sphere indices grouped by cell
  std::vector<int> occupied_;                 ///< cells holding a sphere, ascending
  /// Distinct neighbour cells (self included) of the o-th occupied cell: neighbours_[neighbour_start_[o]
  /// ... neighbour_start_[o + 1]). Flat, and only for occupied cells: it is rebuilt at every evaluation.
  std::vector<int> neighbours_;
  std::vector<int> neighbour_start_;
  /// Per neighbour entry, the period it lies across (an index into shift_): a sphere of that cell
  /// sits at its wrapped position plus the shift, seen from the o-th cell.
  std::vector<std::int8_t> neighbour_shift_;
  std::array<Eigen::Vector3d, 27> shift_;
  std::vector<Eigen::Vector3d> packed_;  ///< wrapped positions, in the order of sorted_
  /// Whether the screen is sound: with three or more cells along every periodic axis each
  /// neighbour cell is one image. Its radius squared covers the rounding of the wrapped positions.
  bool screened_ = false;
  double screen2_ = 0.0;
};

}  // namespace oedo
