// Jacobi-preconditioned conjugate gradients (Hestenes-Stiefel; Saad, Iterative Methods for Sparse
// Linear Systems, Alg. 9.1), stopping on the first direction of non-positive curvature, which
// tells Newton's shift loop the same as a failed Cholesky factorization.
#include "shifted_cg.hpp"

#include <cmath>

namespace oedo::detail {

CgOutcome shifted_cg(const Eigen::SparseMatrix<double>& upper, const Eigen::VectorXd& shift,
                     const std::vector<char>& pinned, const Eigen::VectorXd& b, double tolerance, int max_iterations,
                     Eigen::VectorXd& x, int threads) {
  const Eigen::Index n = b.size();
  CgOutcome out;
  x = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd inverse_diagonal(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    if (pinned[k]) {
      inverse_diagonal[k] = 0.0;  // keeps r, z and p zero there
      continue;
    }
    const double a = upper.coeff(k, k) + shift[k];
    if (!(a > 0.0)) {
      out.stop = CgStop::negative_curvature;  // e_k' A e_k <= 0
      return out;
    }
    inverse_diagonal[k] = 1.0 / a;
  }
  Eigen::SparseMatrix<double, Eigen::RowMajor> rows;
  if (threads > 1) rows = upper.selfadjointView<Eigen::Upper>();
  auto apply = [&](const Eigen::VectorXd& v, Eigen::VectorXd& av) {
    if (threads > 1) {
#pragma omp parallel for schedule(static) num_threads(threads)
      for (Eigen::Index r = 0; r < n; ++r) {
        double sum = shift[r] * v[r];
        for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(rows, r); it; ++it)
          sum += it.value() * v[it.col()];
        av[r] = pinned[r] ? 0.0 : sum;
      }
      return;
    }
    av.noalias() = upper.selfadjointView<Eigen::Upper>() * v;
    av += shift.cwiseProduct(v);
    for (Eigen::Index k = 0; k < n; ++k)
      if (pinned[k]) av[k] = 0.0;
  };
  Eigen::VectorXd r = b;
  for (Eigen::Index k = 0; k < n; ++k)
    if (pinned[k]) r[k] = 0.0;
  const double goal = tolerance * r.norm();
  if (!(r.norm() > goal)) return out;
  Eigen::VectorXd z = inverse_diagonal.cwiseProduct(r);
  Eigen::VectorXd p = z, ap(n);
  double rz = r.dot(z);
  while (true) {
    if (out.iterations >= max_iterations) {
      out.stop = CgStop::iteration_cap;
      return out;
    }
    ++out.iterations;
    apply(p, ap);
    const double curvature = p.dot(ap);
    if (!(curvature > 0.0)) {
      out.stop = CgStop::negative_curvature;
      return out;
    }
    const double alpha = rz / curvature;
    x.noalias() += alpha * p;
    r.noalias() -= alpha * ap;
    if (r.norm() <= goal) return out;
    z = inverse_diagonal.cwiseProduct(r);
    const double rz_next = r.dot(z);
    p = z + (rz_next / rz) * p;
    rz = rz_next;
  }
}

}  // namespace oedo::detail
