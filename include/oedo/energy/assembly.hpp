#pragma once
// The one place that knows global dof indices: local kernels hand over a value, a gradient and a
// Hessian over their stencil, with the global index of each local variable (-1 = not a dof), and
// this scatters them into the global gradient and the Hessian's triplets (both triangles).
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
        if (index[b] >= 0 && h(a, b) != 0.0) triplets.emplace_back(index[a], index[b], h(a, b));
    }
  }

  Need need;
  Eigen::VectorXd gradient;
  std::vector<Eigen::Triplet<double>> triplets;
};

}  // namespace oedo
