#pragma once
// Newton's shifted system (H + diag(shift)) x = b by conjugate gradients, the alternative to a
// sparse factorization (solver.newton_linear = cg): each iteration costs one product with H, about
// linear in N, where a factorization of a dense slab grows about as N^1.4 (bench/README.md,
// bench_krylov). Preconditioned by the diagonal (Jacobi): on the main job's systems at a shift of
// 1e-4 the iterations to a relative residual of 1e-2 stayed at 50-130 from N = 500 to 4000.
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

namespace oedo::detail {

enum class CgStop {
  converged,           ///< |b - A x| <= tolerance |b|
  iteration_cap,       ///< max_iterations reached; x is the last iterate (it lowers the quadratic model)
  negative_curvature,  ///< a direction with p'Ap <= 0: A is not positive definite (x unusable)
};

struct CgOutcome {
  CgStop stop = CgStop::converged;
  int iterations = 0;
};

/// A = H + diag(shift) on the unpinned dofs, H given by its upper triangle (`upper`, read through
/// selfadjointView); pinned rows and columns are left out, x is 0 there (b must be too). x starts
/// from 0, so every iterate before a stop lowers b'x - x'Ax/2 and is a descent direction.
/// threads > 1: the products with H row by row on that many threads, from a full row-major copy
/// (each row summed in one order, so a given thread count repeats its bits; one thread keeps the
/// product from the upper triangle, which reads half the memory).
CgOutcome shifted_cg(const Eigen::SparseMatrix<double>& upper, const Eigen::VectorXd& shift,
                     const std::vector<char>& pinned, const Eigen::VectorXd& b, double tolerance, int max_iterations,
                     Eigen::VectorXd& x, int threads = 1);

}  // namespace oedo::detail
