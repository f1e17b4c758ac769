#include "supernodal_numeric.hpp"

#include <algorithm>
#include <condition_variable>
#include <mutex>

#include <omp.h>

#include "cholmod_wrap.hpp"

extern "C" {
void dsyrk_(const char* uplo, const char* trans, const int* n, const int* k, const double* alpha, const double* a,
            const int* lda, const double* beta, double* c, const int* ldc);
void dgemm_(const char* transa, const char* transb, const int* m, const int* n, const int* k, const double* alpha,
            const double* a, const int* lda, const double* b, const int* ldb, const double* beta, double* c,
            const int* ldc);
void dtrsm_(const char* side, const char* uplo, const char* transa, const char* diag, const int* m, const int* n,
            const double* alpha, const double* a, const int* lda, double* b, const int* ldb);
void dpotrf_(const char* uplo, const int* n, double* a, const int* lda, int* info);
}

namespace oedo::detail {

void SupernodalNumeric::plan(const cholmod_factor* L) {
  const int ns = static_cast<int>(L->nsuper);
  const int* super = static_cast<const int*>(L->super);
  const int* pi = static_cast<const int*>(L->pi);
  const int* ls = static_cast<const int*>(L->s);
  super_.assign(super, super + ns + 1);
  std::vector<int> owner(L->n);
  for (int s = 0; s < ns; ++s) std::fill(owner.begin() + super[s], owner.begin() + super[s + 1], s);
  updates_.assign(ns, {});
  parent_.assign(ns, -1);
  children_.assign(ns, 0);
  work_size_ = 0;
  for (int d = 0; d < ns; ++d) {
    int p = pi[d] + (super[d + 1] - super[d]);
    const int end = pi[d + 1];
    if (p < end) {
      parent_[d] = owner[ls[p]];
      ++children_[parent_[d]];
    }
    // d's rows below its own columns are sorted: each supernode they fall in takes a run of them.
    while (p < end) {
      const int s = owner[ls[p]];
      int q = p;
      while (q < end && ls[q] < super[s + 1]) ++q;
      updates_[s].push_back({d, p, q});
      work_size_ = std::max(work_size_, static_cast<std::size_t>(end - p) * static_cast<std::size_t>(q - p));
      p = q;
    }
  }
}

int SupernodalNumeric::factorize_supernode(int s, const cholmod_sparse* lower, cholmod_factor* L,
                                           std::vector<int>& map, std::vector<double>& work) const {
  const int* pi = static_cast<const int*>(L->pi);
  const int* px = static_cast<const int*>(L->px);
  const int* ls = static_cast<const int*>(L->s);
  double* const lx = static_cast<double*>(L->x);
  const int k1 = super_[s], k2 = super_[s + 1], nscol = k2 - k1;
  const int psi = pi[s], nsrow = pi[s + 1] - psi;
  double* const block = lx + px[s];  // nsrow x nscol, column-major

  for (int i = 0; i < nsrow; ++i) map[ls[psi + i]] = i;
  std::fill(block, block + static_cast<std::size_t>(nsrow) * nscol, 0.0);
  const int* ap = static_cast<const int*>(lower->p);
  const int* ai = static_cast<const int*>(lower->i);
  const double* ax = static_cast<const double*>(lower->x);
  for (int j = k1; j < k2; ++j) {
    double* const column = block + static_cast<std::size_t>(j - k1) * nsrow;
    for (int p = ap[j]; p < ap[j + 1]; ++p) column[map[ai[p]]] += ax[p];
  }

  const double one = 1.0, zero = 0.0;
  for (const Update& u : updates_[s]) {
    const int ndcol = super_[u.d + 1] - super_[u.d];
    const int ndrow = pi[u.d + 1] - pi[u.d];
    const int ndrow1 = u.last - u.first;     // d's rows inside s's columns
    const int ndrow2 = pi[u.d + 1] - u.first;  // and all its rows below them
    const double* const rows = lx + px[u.d] + (u.first - pi[u.d]);
    double* const c = work.data();  // ndrow2 x ndrow1: L_d(rows, :) L_d(s's rows, :)'
    dsyrk_("L", "N", &ndrow1, &ndcol, &one, rows, &ndrow, &zero, c, &ndrow2);
    if (ndrow2 > ndrow1) {
      const int below = ndrow2 - ndrow1;
      dgemm_("N", "T", &below, &ndrow1, &ndcol, &one, rows + ndrow1, &ndrow, rows, &ndrow, &zero, c + ndrow1, &ndrow2);
    }
    for (int jj = 0; jj < ndrow1; ++jj) {
      double* const column = block + static_cast<std::size_t>(ls[u.first + jj] - k1) * nsrow;
      const double* const update = c + static_cast<std::size_t>(jj) * ndrow2;
      for (int ii = jj; ii < ndrow2; ++ii) column[map[ls[u.first + ii]]] -= update[ii];
    }
  }

  int info = 0;
  dpotrf_("L", &nscol, block, &nsrow, &info);
  if (info != 0) return info > 0 ? info : 1;
  if (nsrow > nscol) {
    const int below = nsrow - nscol;
    dtrsm_("R", "L", "T", "N", &below, &nscol, &one, block, &nsrow, block + nscol, &nsrow);
  }
  return 0;
}

FactorStatus SupernodalNumeric::factorize(const cholmod_sparse* lower, cholmod_factor* L, cholmod_common* c,
                                          int threads) {
  if (!L->is_super || static_cast<int>(L->nsuper) + 1 != static_cast<int>(super_.size())) return FactorStatus::fatal;
  if (L->xtype == CHOLMOD_PATTERN && !cholmod_change_factor(CHOLMOD_REAL, 1, 1, 1, 1, L, c))
    return FactorStatus::fatal;
  L->is_ll = 1;
  const int n = static_cast<int>(L->n), ns = static_cast<int>(L->nsuper);
  int failed = n;  // the smallest failed column found

  // Each worker's map and update block, kept from call to call rather than allocated and zeroed at
  // each (the difference is within this machine's noise at N = 500: bench_kernels --own-numeric).
  const int workers = threads <= 1 || ns < 2 ? 1 : threads;
  if (static_cast<int>(maps_.size()) < workers) {
    maps_.resize(workers);
    works_.resize(workers);
  }
  const std::size_t work_size = std::max<std::size_t>(work_size_, 1);
  for (int t = 0; t < workers; ++t) {
    if (maps_[t].size() < static_cast<std::size_t>(n)) maps_[t].resize(n);
    if (works_[t].size() < work_size) works_[t].resize(work_size);
  }

  if (workers == 1) {
    for (int s = 0; s < ns && failed == n; ++s)
      if (const int info = factorize_supernode(s, lower, L, maps_[0], works_[0])) failed = super_[s] + info - 1;
  } else {
    // The workers take supernodes whose children are all done, in the order they become ready; a
    // supernode's result does not depend on that order.
    std::mutex mutex;
    std::condition_variable changed;
    std::vector<int> ready;
    std::vector<int> waiting(children_);
    for (int s = ns - 1; s >= 0; --s)
      if (waiting[s] == 0) ready.push_back(s);  // popped from the back: lowest index first
    int done = 0;
    bool stop = false;
    auto worker = [&](std::vector<int>& map, std::vector<double>& work) {
      std::unique_lock<std::mutex> lock(mutex);
      while (true) {
        changed.wait(lock, [&] { return stop || done == ns || !ready.empty(); });
        if (stop || done == ns) return;
        const int s = ready.back();
        ready.pop_back();
        lock.unlock();
        const int info = factorize_supernode(s, lower, L, map, work);
        lock.lock();
        ++done;
        if (info) {
          failed = std::min(failed, super_[s] + info - 1);
          stop = true;
        } else if (parent_[s] >= 0 && --waiting[parent_[s]] == 0) {
          ready.push_back(parent_[s]);
        }
        changed.notify_all();
      }
    };
    // On OpenMP's own threads, those the energy terms run on: a thread of its own beside them
    // competed with libgomp's idle workers, which spin for a while after each region (a Newton pass
    // on two threads took 56 s of wall against 52 s with the numeric factorization on one).
#pragma omp parallel num_threads(workers)
    {
      const int t = omp_get_thread_num();  // fewer than asked inside another team
      worker(maps_[t], works_[t]);
    }
  }
  L->minor = static_cast<size_t>(failed);
  if (failed < n) {
    c->status = CHOLMOD_NOT_POSDEF;
    return FactorStatus::not_positive_definite;
  }
  return FactorStatus::ok;
}

}  // namespace oedo::detail
