#pragma once
// A change of variables that preconditions L-BFGS with the Hessian of a reference state: v = T u
// with T = P' L^-T, where L L' = P (A + mu I) P' is CHOLMOD's factorization of the (scaled)
// Hessian A, shifted until positive definite. In u the reference's curvature is the identity
// (where the shift is small), so NLopt's L-BFGS, which only sees u, starts from a Newton-like
// metric instead of a scalar one. T costs two triangular solves per application.
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

#include "cholmod_wrap.hpp"

namespace oedo::detail {

class HessianPreconditioner {
 public:
  /// Preconditions A = S h S (S = diag(scale), or 1 if scale is empty; h's upper triangle is read):
  /// the objective's Hessian in the variables v. group: DofMap::groups() of its dofs. Shifts A by
  /// mu I, from min_shift up by tenfold steps, until it factorizes; ok() is false if no shift up to
  /// max_shift does.
  HessianPreconditioner(const Eigen::SparseMatrix<double>& h, const Eigen::VectorXd& scale,
                        const std::vector<int>& group, double min_shift, double max_shift);

  bool ok() const { return ok_; }
  double shift() const { return mu_; }
  int factorizations() const { return factorizations_; }
  /// v = T u
  Eigen::VectorXd to_v(const Eigen::VectorXd& u);
  /// T' g: the gradient in u of a function whose gradient in v is g
  Eigen::VectorXd gradient_to_u(const Eigen::VectorXd& g);

 private:
  CholmodCommon common_{true};
  UpperBlockMatrix matrix_{common_.get()};
  CholmodFactor factor_{common_.get()};
  bool ok_ = false;
  double mu_ = 0.0;
  int factorizations_ = 0;
};

}  // namespace oedo::detail
