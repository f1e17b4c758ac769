#include "shift_speculation.hpp"

#include <omp.h>

namespace oedo::detail {

ShiftSpeculation::ShiftSpeculation() : common_(true), factor_(common_.get()) {}

ShiftSpeculation::~ShiftSpeculation() {
  if (a_) cholmod_free_sparse(&a_, common_.get());
}

FactorStatus ShiftSpeculation::factorize_pair(UpperBlockMatrix& matrix, CholmodFactor& factor,
                                              const Eigen::SparseMatrix<double>& h, const std::vector<char>& pinned,
                                              const Eigen::VectorXd& diag, double mu, double next) {
  ready_ = false;
  // A new analysis means a new pattern: copy both (once per analysis, a small part of a
  // factorization's cost).
  if (factor_.generation() != factor.generation() || !a_) {
    if (a_) cholmod_free_sparse(&a_, common_.get());
    a_ = cholmod_copy_sparse(const_cast<cholmod_sparse*>(matrix.get()), common_.get());
    if (!a_ || !factor_.copy_analysis(factor)) {
      if (a_) cholmod_free_sparse(&a_, common_.get());
      matrix.fill(h, Eigen::VectorXd(), pinned, mu * diag);
      return factor.factorize(matrix.get());
    }
  }
  FactorStatus first = FactorStatus::fatal, second = FactorStatus::fatal;
  // Two threads of oedo's own; CHOLMOD's nested loops stay serial (SerialOpenMP, cholmod_wrap.cpp).
  const int saved = omp_get_max_active_levels();
  omp_set_max_active_levels(1);
#pragma omp parallel sections num_threads(2)
  {
#pragma omp section
    {
      matrix.fill(h, Eigen::VectorXd(), pinned, mu * diag);
      first = factor.factorize(matrix.get());
    }
#pragma omp section
    {
      fill_upper(a_, h, Eigen::VectorXd(), pinned, next * diag);
      second = factor_.factorize(a_);
    }
  }
  omp_set_max_active_levels(saved);
  ++factorizations_;
  ready_ = true;
  ready_mu_ = next;
  ready_status_ = second;
  return first;
}

}  // namespace oedo::detail
