#include "hessian_preconditioner.hpp"

namespace oedo::detail {

HessianPreconditioner::HessianPreconditioner(const Eigen::SparseMatrix<double>& h, const Eigen::VectorXd& scale,
                                             const std::vector<int>& group, double min_shift, double max_shift) {
  const int n = static_cast<int>(h.rows());
  matrix_.update_pattern(h, group);
  if (!factor_.analyze(matrix_.get())) return;
  for (double mu = min_shift; mu <= max_shift; mu *= 10.0) {
    matrix_.fill(h, scale, {}, Eigen::VectorXd::Constant(n, mu));
    ++factorizations_;
    const FactorStatus status = factor_.factorize(matrix_.get());
    if (status == FactorStatus::fatal) return;
    if (status == FactorStatus::ok) {
      ok_ = true;
      mu_ = mu;
      return;
    }
  }
}

Eigen::VectorXd HessianPreconditioner::to_v(const Eigen::VectorXd& u) {
  return factor_.solve(factor_.solve(u, CHOLMOD_Lt), CHOLMOD_Pt);
}

Eigen::VectorXd HessianPreconditioner::gradient_to_u(const Eigen::VectorXd& g) {
  return factor_.solve(factor_.solve(g, CHOLMOD_P), CHOLMOD_L);
}

}  // namespace oedo::detail
