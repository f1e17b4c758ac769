#pragma once
// The one place that knows global dof indices: local kernels hand over a value, a gradient and a
// Hessian over their stencil, with the global index of each local variable (-1 = not a dof), and
// this scatters them into the global gradient and the Hessian's triplets. Only the upper triangle
// (row <= col) is stored: the solvers factorize it alone, and the lower half doubled the triplets
// every Hessian evaluation writes and the conversion to a matrix reads (Evaluation::hessian
// mirrors it for a caller that wants both).
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

namespace oedo {

enum class Need { value, gradient, hessian };

struct Assembly {
  Assembly(int n_dofs, Need need) : need(need) {
    if (need != Need::value) gradient = Eigen::VectorXd::Zero(n_dofs);
  }

  template <class Index, class Grad, class Hess>
  void scatter(const Index& index, const Grad& g, const Hess& h) {
    if (need == Need::value) return;
    const int n = static_cast<int>(index.size());
    for (int a = 0; a < n; ++a)
      if (index[a] >= 0) gradient[index[a]] += g[a];
    if (need != Need::hessian) return;
    for (int a = 0; a < n; ++a) {
      if (index[a] < 0) continue;
      for (int b = 0; b < n; ++b)
        if (index[b] >= index[a] && h(a, b) != 0.0) triplets.emplace_back(index[a], index[b], h(a, b));
    }
  }

  /// Direct adds for kernels that know their blocks (index -1 = not a dof, skipped). Exact zeros
  /// are dropped as in scatter, so both give the same sparsity pattern.
  void add_vector(int row, const Eigen::Vector3d& g) {
    if (row >= 0) gradient.segment<3>(row) += g;
  }
  /// Callers add both (row, col) and (col, row) blocks; the entries below the diagonal are dropped.
  void add_block(int row, int col, const Eigen::Matrix3d& h) {
    if (row < 0 || col < 0 || row > col + 2) return;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
        if (row + a <= col + b && h(a, b) != 0.0) triplets.emplace_back(row + a, col + b, h(a, b));
  }
  /// A 3-vector column at (row..row+2, col) and its transpose at (col, row..row+2): of each pair,
  /// the entry on or above the diagonal (both on it).
  void add_column(int row, int col, const Eigen::Vector3d& v) {
    if (row < 0 || col < 0) return;
    for (int a = 0; a < 3; ++a)
      if (v[a] != 0.0) {
        if (row + a <= col) triplets.emplace_back(row + a, col, v[a]);
        if (col <= row + a) triplets.emplace_back(col, row + a, v[a]);
      }
  }
  void add_gradient(int row, double v) {
    if (row >= 0) gradient[row] += v;
  }
  /// Dropped below the diagonal, like add_block.
  void add_entry(int row, int col, double v) {
    if (row >= 0 && row <= col && v != 0.0) triplets.emplace_back(row, col, v);
  }

  /// Adds another assembly of the same dofs (a thread's part), after this one's triplets.
  void merge(Assembly&& part) {
    if (need == Need::value) return;
    gradient += part.gradient;
    if (triplets.empty())
      triplets = std::move(part.triplets);
    else
      triplets.insert(triplets.end(), part.triplets.begin(), part.triplets.end());
  }

  Need need;
  Eigen::VectorXd gradient;
  std::vector<Eigen::Triplet<double>> triplets;  ///< the Hessian's upper triangle, duplicates to be summed
};

}  // namespace oedo
