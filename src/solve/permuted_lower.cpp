#include "permuted_lower.hpp"

#include <algorithm>
#include <cstring>
#include <utility>

namespace oedo::detail {

PermutedLower::~PermutedLower() {
  if (lower_) cholmod_free_sparse(&lower_, c_);
}

bool PermutedLower::same_input(const cholmod_sparse* a, const int* perm) const {
  const int n = static_cast<int>(a->ncol);
  if (!lower_ || static_cast<int>(col_.size()) != n + 1) return false;
  const int* ap = static_cast<const int*>(a->p);
  const int* ai = static_cast<const int*>(a->i);
  // Compared whole, not trusted by address: a pattern rebuilt in place would be invisible to that.
  return std::equal(col_.begin(), col_.end(), ap) && static_cast<int>(row_.size()) == ap[n] &&
         std::memcmp(row_.data(), ai, sizeof(int) * row_.size()) == 0 &&
         std::memcmp(perm_.data(), perm, sizeof(int) * n) == 0;
}

bool PermutedLower::build(const cholmod_sparse* a, const int* perm) {
  const int n = static_cast<int>(a->ncol);
  const int* ap = static_cast<const int*>(a->p);
  const int* ai = static_cast<const int*>(a->i);
  const int nnz = ap[n];
  col_.assign(ap, ap + n + 1);
  row_.assign(ai, ai + nnz);
  perm_.assign(perm, perm + n);
  std::vector<int> inverse(n);
  for (int i = 0; i < n; ++i) inverse[perm[i]] = i;

  // Where entry k of a lands: column min(i, j), row max(i, j) of P A P'. Entries below a's
  // diagonal are not part of an upper triangle (CHOLMOD ignores them too).
  std::vector<int> count(n + 1, 0);
  target_.assign(nnz, -1);
  for (int c = 0; c < n; ++c)
    for (int k = ap[c]; k < ap[c + 1]; ++k)
      if (ai[k] <= c) ++count[std::min(inverse[ai[k]], inverse[c]) + 1];
  for (int j = 0; j < n; ++j) count[j + 1] += count[j];
  if (lower_) cholmod_free_sparse(&lower_, c_);
  lower_ = cholmod_allocate_sparse(n, n, std::max(count[n], 1), 1, 1, -1, CHOLMOD_REAL, c_);
  if (!lower_) return false;
  int* lp = static_cast<int*>(lower_->p);
  int* li = static_cast<int*>(lower_->i);
  std::copy(count.begin(), count.end(), lp);
  // Each column's (row, source entry), sorted by row as CHOLMOD's transpose leaves them.
  std::vector<std::pair<int, int>> entries(count[n]);
  std::vector<int> next(count.begin(), count.end() - 1);
  for (int c = 0; c < n; ++c)
    for (int k = ap[c]; k < ap[c + 1]; ++k) {
      if (ai[k] > c) continue;
      const int i = inverse[ai[k]], j = inverse[c];
      entries[next[std::min(i, j)]++] = {std::max(i, j), k};
    }
  for (int j = 0; j < n; ++j) {
    std::sort(entries.begin() + lp[j], entries.begin() + lp[j + 1]);
    for (int q = lp[j]; q < lp[j + 1]; ++q) {
      li[q] = entries[q].first;
      target_[entries[q].second] = q;
    }
  }
  ++builds_;
  return true;
}

cholmod_sparse* PermutedLower::of(const cholmod_sparse* a, const int* perm, int threads) {
  if (!same_input(a, perm) && !build(a, perm)) return nullptr;
  const double* ax = static_cast<const double*>(a->x);
  double* lx = static_cast<double*>(lower_->x);
  const int* target = target_.data();
  const int nnz = static_cast<int>(target_.size());
  threads = std::max(threads, 1);
#pragma omp parallel for num_threads(threads) schedule(static) if (threads > 1)
  for (int k = 0; k < nnz; ++k)
    if (target[k] >= 0) lx[target[k]] = ax[k];
  return lower_;
}

}  // namespace oedo::detail
