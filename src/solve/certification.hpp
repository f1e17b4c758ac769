#pragma once
// What the inertia count (hessian_inertia, newton.hpp) and Newton's certification on its own
// factorization share: the Jacobi scale S_ii = max(|H_ii|, floor * median |H_jj|)^-1/2 (the median
// over unpinned nonzero diagonals) and the words of their verdicts.
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <string>
#include <vector>

#include "oedo/solve/newton.hpp"

namespace oedo::detail {

/// hessian: the upper triangle (or both) of a symmetric matrix; pinned: empty or one flag per row.
Eigen::VectorXd inertia_scale(const Eigen::SparseMatrix<double>& hessian, const std::vector<char>& pinned,
                              double floor);

/// The message of a count that found no eigenvalue of S H S below -shift and did not count the rest.
std::string no_negative_eigenvalue_message(double shift);

/// The message of a count of every class (in.negative, in.near_zero, in.positive).
std::string all_counts_message(const Inertia& in, double shift);

}  // namespace oedo::detail
