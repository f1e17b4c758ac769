#include "supernodal_numeric.hpp"

#include <omp.h>

#include <algorithm>
#include <condition_variable>
#include <mutex>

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
  parent_.assign(ns, -1);
  children_.assign(ns, 0);
  panel_begin_.assign(ns + 1, 0);
  panel_first_.clear();
  panel_super_.clear();
  for (int s = 0; s < ns; ++s) {
    panel_begin_[s] = static_cast<int>(panel_first_.size());
    const int nscol = super[s + 1] - super[s];
    const int panels = std::max(nscol / panel_width_, 1);  // each of width [width, 2 width) when split
    for (int q = 0; q < panels; ++q) {
      panel_first_.push_back(super[s] + static_cast<int>(static_cast<long>(q) * nscol / panels));
      panel_super_.push_back(s);
    }
  }
  const int np = static_cast<int>(panel_first_.size());
  panel_begin_[ns] = np;
  panel_first_.push_back(static_cast<int>(L->n));
  std::vector<int> owner(L->n);  // column -> panel
  for (int g = 0; g < np; ++g) std::fill(owner.begin() + panel_first_[g], owner.begin() + panel_first_[g + 1], g);

  updates_.assign(np, {});
  work_size_ = 0;
  for (int d = 0; d < ns; ++d) {
    int p = pi[d] + (super[d + 1] - super[d]);
    const int end = pi[d + 1];
    if (p < end) {
      parent_[d] = panel_super_[owner[ls[p]]];
      ++children_[parent_[d]];
    }
    // d's rows below its own columns are sorted: each panel they fall in takes a run of them.
    while (p < end) {
      const int g = owner[ls[p]];
      int q = p;
      while (q < end && ls[q] < panel_first_[g + 1]) ++q;
      updates_[g].push_back({d, p, q});
      work_size_ = std::max(work_size_, static_cast<std::size_t>(end - p) * static_cast<std::size_t>(q - p));
      p = q;
    }
  }
}

SupernodalNumeric::PanelBlock SupernodalNumeric::panel_block(int g, cholmod_factor* L) const {
  const int* pi = static_cast<const int*>(L->pi);
  const int* px = static_cast<const int*>(L->px);
  const int s = panel_super_[g];
  return {static_cast<double*>(L->x) + px[s], pi[s + 1] - pi[s], panel_first_[g] - super_[s],
          panel_first_[g + 1] - panel_first_[g]};
}

void SupernodalNumeric::gather_and_update(int g, const cholmod_sparse* lower, cholmod_factor* L, Workspace& w) const {
  const int* pi = static_cast<const int*>(L->pi);
  const int* px = static_cast<const int*>(L->px);
  const int* ls = static_cast<const int*>(L->s);
  const double* const lx = static_cast<const double*>(L->x);
  const PanelBlock b = panel_block(g, L);
  const int s = panel_super_[g], k1 = super_[s], psi = pi[s];

  for (int i = 0; i < b.ld; ++i) w.map[ls[psi + i]] = i;
  std::fill(b.column(b.offset), b.column(b.offset + b.width), 0.0);
  const int* ap = static_cast<const int*>(lower->p);
  const int* ai = static_cast<const int*>(lower->i);
  const double* ax = static_cast<const double*>(lower->x);
  for (int j = k1 + b.offset; j < k1 + b.offset + b.width; ++j) {
    double* const column = b.column(j - k1);
    for (int p = ap[j]; p < ap[j + 1]; ++p) column[w.map[ai[p]]] += ax[p];
  }

  const double one = 1.0, zero = 0.0;
  for (const Update& u : updates_[g]) {
    const int ndcol = super_[u.d + 1] - super_[u.d];
    const int ndrow = pi[u.d + 1] - pi[u.d];
    const int ndrow1 = u.last - u.first;       // d's rows inside the panel's columns
    const int ndrow2 = pi[u.d + 1] - u.first;  // and all its rows below them
    const double* const rows = lx + px[u.d] + (u.first - pi[u.d]);
    double* const c = w.work.data();  // ndrow2 x ndrow1: L_d(rows, :) L_d(the panel's rows, :)'
    dsyrk_("L", "N", &ndrow1, &ndcol, &one, rows, &ndrow, &zero, c, &ndrow2);
    if (ndrow2 > ndrow1) {
      const int below = ndrow2 - ndrow1;
      dgemm_("N", "T", &below, &ndrow1, &ndcol, &one, rows + ndrow1, &ndrow, rows, &ndrow, &zero, c + ndrow1, &ndrow2);
    }
    for (int jj = 0; jj < ndrow1; ++jj) {
      double* const column = b.column(ls[u.first + jj] - k1);
      const double* const update = c + static_cast<std::size_t>(jj) * ndrow2;
      for (int ii = jj; ii < ndrow2; ++ii) column[w.map[ls[u.first + ii]]] -= update[ii];
    }
  }
}

void SupernodalNumeric::update_from_panel(int p, int g, cholmod_factor* L) const {
  const PanelBlock b = panel_block(g, L);
  const int wp = panel_block(p, L).width, rows = b.rows_from_diagonal();
  const double* const a = b.column(panel_first_[p] - super_[panel_super_[g]]) + b.offset;  // L(b's rows, p)
  double* const c = b.diagonal();
  const double minus_one = -1.0, one = 1.0;
  dsyrk_("L", "N", &b.width, &wp, &minus_one, a, &b.ld, &one, c, &b.ld);
  if (rows > b.width) {
    const int below = rows - b.width;
    dgemm_("N", "T", &below, &b.width, &wp, &minus_one, a + b.width, &b.ld, a, &b.ld, &one, c + b.width, &b.ld);
  }
}

int SupernodalNumeric::factorize_panel(int g, cholmod_factor* L) const {
  const PanelBlock b = panel_block(g, L);
  const int rows = b.rows_from_diagonal();
  double* const diagonal = b.diagonal();
  int info = 0;
  dpotrf_("L", &b.width, diagonal, &b.ld, &info);
  if (info != 0) return info > 0 ? info : 1;
  if (rows > b.width) {
    const int below = rows - b.width;
    const double one = 1.0;
    dtrsm_("R", "L", "T", "N", &below, &b.width, &one, diagonal, &b.ld, diagonal + b.width, &b.ld);
  }
  return 0;
}

int SupernodalNumeric::run_stage(int g, int k, const cholmod_sparse* lower, cholmod_factor* L, Workspace& w) const {
  if (k == 0) {
    gather_and_update(g, lower, L, w);
    return 0;
  }
  if (k + 1 < stages(g)) {
    update_from_panel(panel_begin_[panel_super_[g]] + k - 1, g, L);
    return 0;
  }
  return factorize_panel(g, L);
}

FactorStatus SupernodalNumeric::factorize(const cholmod_sparse* lower, cholmod_factor* L, cholmod_common* c,
                                          int threads) {
  if (!L->is_super || static_cast<int>(L->nsuper) + 1 != static_cast<int>(super_.size())) return FactorStatus::fatal;
  if (L->xtype == CHOLMOD_PATTERN && !cholmod_change_factor(CHOLMOD_REAL, 1, 1, 1, 1, L, c)) return FactorStatus::fatal;
  L->is_ll = 1;
  const int n = static_cast<int>(L->n), ns = static_cast<int>(L->nsuper);
  int failed = n;  // the smallest failed column found

  // Each worker's map and update block, kept from call to call rather than allocated and zeroed at
  // each (the difference is within this machine's noise at N = 500: bench_kernels --own-numeric).
  const int workers = threads <= 1 || panel_begin_[ns] < 2 ? 1 : threads;  // panel_begin_[ns]: the panels
  if (static_cast<int>(workspaces_.size()) < workers) workspaces_.resize(workers);
  const std::size_t work_size = std::max<std::size_t>(work_size_, 1);
  for (int t = 0; t < workers; ++t) {
    if (workspaces_[t].map.size() < static_cast<std::size_t>(n)) workspaces_[t].map.resize(n);
    if (workspaces_[t].work.size() < work_size) workspaces_[t].work.resize(work_size);
  }

  if (workers == 1) {
    // Panel by panel, each panel's stages in order: one of the orders the workers below may take.
    const int np = panel_begin_[ns];
    for (int g = 0; g < np && failed == n; ++g)
      for (int k = 0; k < stages(g); ++k)
        if (const int info = run_stage(g, k, lower, L, workspaces_[0])) {
          failed = panel_first_[g] + info - 1;
          break;
        }
  } else {
    factorize_in_parallel(lower, L, workers, failed);
  }
  L->minor = static_cast<size_t>(failed);
  if (failed < n) {
    c->status = CHOLMOD_NOT_POSDEF;
    return FactorStatus::not_positive_definite;
  }
  return FactorStatus::ok;
}

void SupernodalNumeric::factorize_in_parallel(const cholmod_sparse* lower, cholmod_factor* L, int workers,
                                              int& failed) {
  // A panel's stages run one after another, each once its inputs are final: stage 0 once its
  // supernode's children are done, stage k (an earlier panel's update) once that panel is
  // factorized. Which worker runs a stage, and when, does not change what it computes.
  const int ns = static_cast<int>(super_.size()) - 1, np = panel_begin_[ns];
  std::mutex mutex;
  std::condition_variable changed;
  std::vector<int> ready;               // panels whose next stage may run, none of them running
  std::vector<int> next(np, 0);         // per panel: its next stage
  std::vector<char> busy(np, 0);        // per panel: in `ready` or running
  std::vector<int> waiting(children_);  // per supernode: children not yet done
  int done = 0;                         // supernodes
  bool stop = false;
  auto factorized = [&](int p) { return next[p] == stages(p); };
  auto may_run = [&](int g) {
    const int k = next[g], s = panel_super_[g];
    if (k == 0) return waiting[s] == 0;
    if (k + 1 < stages(g)) return factorized(panel_begin_[s] + k - 1);
    return k < stages(g);
  };
  auto offer = [&](int g) {  // with the lock held; true if g was queued
    if (busy[g] || !may_run(g)) return false;
    busy[g] = 1;
    ready.push_back(g);
    return true;
  };
  for (int s = ns - 1; s >= 0; --s)
    if (waiting[s] == 0)
      for (int g = panel_begin_[s + 1] - 1; g >= panel_begin_[s]; --g) offer(g);  // popped lowest first

  auto worker = [&](Workspace& w) {
    std::unique_lock<std::mutex> lock(mutex);
    while (true) {
      changed.wait(lock, [&] { return stop || done == ns || !ready.empty(); });
      if (stop || done == ns) return;
      const int g = ready.back();
      ready.pop_back();
      // Runs the panel's stages while they may run; hands the panel back when one must wait.
      while (true) {
        const int k = next[g];
        lock.unlock();
        const int info = run_stage(g, k, lower, L, w);
        lock.lock();
        if (info) {
          failed = std::min(failed, panel_first_[g] + info - 1);
          stop = true;
          changed.notify_all();
        }
        if (stop) return;
        ++next[g];
        const int s = panel_super_[g];
        if (factorized(g)) {  // later panels of s may take its update
          bool notify = false;
          for (int h = g + 1; h < panel_begin_[s + 1]; ++h) notify |= offer(h);
          if (g + 1 == panel_begin_[s + 1]) {  // the supernode is done
            ++done;
            if (parent_[s] >= 0 && --waiting[parent_[s]] == 0)
              for (int h = panel_begin_[parent_[s] + 1] - 1; h >= panel_begin_[parent_[s]]; --h) offer(h);
            notify = true;
          }
          busy[g] = 0;
          if (notify) changed.notify_all();
          break;
        }
        if (!may_run(g)) {
          busy[g] = 0;
          break;
        }
      }
    }
  };
  // On OpenMP's own threads, those the energy terms run on: a thread of its own beside them
  // competed with libgomp's idle workers, which spin for a while after each region (a Newton pass
  // on two threads took 56 s of wall against 52 s with the numeric factorization on one).
#pragma omp parallel num_threads(workers)
  {
    const int t = omp_get_thread_num();  // fewer than asked inside another team
    worker(workspaces_[t]);
  }
}

}  // namespace oedo::detail
