#pragma once
// A Newton shift search on two threads. Where H is indefinite (a rearrangement) about one
// factorization of H + mu D in three fails, and Newton then tries the next shift it would try
// anyway: on five heavy first passes of the main job the failures took 17 % of the CPU, all of
// it serial (bench/README.md, session 27). Here the next shift is factorized on a second thread
// beside the one Newton asked for, so that a failed shift costs no wall time; Newton picks the
// same shifts in the same order as on one thread, so the steps, and every result, are the same
// bit for bit. Off by default since session 28 (NewtonOptions::speculative_shifts): two
// factorizations at once run 1.2-1.3x slower each, which now costs more than the failures hide.
// Needs a BLAS that two threads may call at once (blas_allows_concurrent_calls).
#include <Eigen/SparseCore>
#include <vector>

#include "cholmod_wrap.hpp"

namespace oedo::detail {

class ShiftSpeculation {
 public:
  ShiftSpeculation();
  ~ShiftSpeculation();
  ShiftSpeculation(const ShiftSpeculation&) = delete;
  ShiftSpeculation& operator=(const ShiftSpeculation&) = delete;

  /// On two threads: fills `matrix` with H + mu diag and factorizes it into `factor` (returned), and
  /// the same at shift `next` into this object's own factor, which `take(next)` then hands over.
  /// `factor` must hold the analysis of matrix's pattern.
  FactorStatus factorize_pair(UpperBlockMatrix& matrix, CholmodFactor& factor, const Eigen::SparseMatrix<double>& h,
                              const std::vector<char>& pinned, const Eigen::VectorXd& diag, double mu, double next);
  /// True if the factorization at `mu` is ready (the last pair's second shift, not yet forgotten).
  bool holds(double mu) const { return ready_ && mu == ready_mu_; }
  /// The ready factorization's status; its factor is factor() until the next pair.
  FactorStatus take() {
    ready_ = false;
    return ready_status_;
  }
  CholmodFactor& factor() { return factor_; }
  /// The ready factorization is not to be used (another system is being solved).
  void forget() { ready_ = false; }
  /// Factorizations made on the second thread, used or not.
  int factorizations() const { return factorizations_; }

 private:
  CholmodCommon common_;
  CholmodFactor factor_;
  cholmod_sparse* a_ = nullptr;  ///< a copy of the pattern of the matrix the analysis is of
  bool ready_ = false;
  double ready_mu_ = 0.0;
  FactorStatus ready_status_ = FactorStatus::fatal;
  int factorizations_ = 0;
};

}  // namespace oedo::detail
