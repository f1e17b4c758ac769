#pragma once
// A sparse positive definite matrix wide enough for CHOLMOD's supernodal factorization, for the
// tests of the factorization's plumbing: the 3D Laplacian of an n^3 grid plus 7 I (and a small
// varying diagonal, so that no two columns are alike), its upper triangle.
#include <Eigen/SparseCore>
#include <vector>

namespace oedo::testing {

inline Eigen::SparseMatrix<double> grid_laplacian_upper(int n) {
  const int size = n * n * n;
  std::vector<Eigen::Triplet<double>> t;
  auto index = [n](int x, int y, int z) { return (z * n + y) * n + x; };
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const int i = index(x, y, z);
        t.emplace_back(i, i, 7.0 + 1e-3 * (i % 17));
        if (x + 1 < n) t.emplace_back(i, index(x + 1, y, z), -1.0);
        if (y + 1 < n) t.emplace_back(i, index(x, y + 1, z), -1.0);
        if (z + 1 < n) t.emplace_back(i, index(x, y, z + 1), -1.0);
      }
  Eigen::SparseMatrix<double> h(size, size);
  h.setFromTriplets(t.begin(), t.end());
  return h;
}

}  // namespace oedo::testing
