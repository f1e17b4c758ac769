// CHOLMOD ownership and the block-pattern upper triangle (see cholmod_wrap.hpp). CHOLMOD's own
// printing is silenced: every status is turned into a FactorStatus and reported by the caller.
#include "cholmod_wrap.hpp"

#include "block_cache.hpp"
#include "oedo/solve/blas_library.hpp"

#include <omp.h>

#include <algorithm>
#include <iterator>
#include <memory>
#include <mutex>
#include <stdexcept>

namespace oedo::detail {

namespace {

/// CHOLMOD as Debian builds it runs the loops of its supernodal factorization on
/// CHOLMOD_OMP_NUM_THREADS = 4 OpenMP threads, whatever OMP_NUM_THREADS says. On this 2-core
/// machine that meant 822155 futex calls in the 187 factorizations of one compaction step and 1.5x
/// the CPU time of a serial CHOLMOD (bench/README.md). OpenMP regions inside a call stay serial
/// (max-active-levels 0), and so run as plain calls (serial_regions.hpp); the energy terms keep
/// their own threads outside it.
/// The ICV is one per process, and two threads may be inside CHOLMOD at once (ShiftSpeculation):
/// the first scope to open sets it, the last to close restores it.
class SerialOpenMP {
 public:
  SerialOpenMP() {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (open_++ == 0) {
      saved_ = omp_get_max_active_levels();
      omp_set_max_active_levels(0);
    }
  }
  ~SerialOpenMP() {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (--open_ == 0) omp_set_max_active_levels(saved_);
  }
  SerialOpenMP(const SerialOpenMP&) = delete;
  SerialOpenMP& operator=(const SerialOpenMP&) = delete;

 private:
  static inline std::mutex mutex_;
  static inline int open_ = 0;
  static inline int saved_ = 0;
};

}  // namespace

CholmodCommon::CholmodCommon(bool ll) {
  install_cholmod_block_cache();
  keep_blas_on_one_thread();
  cholmod_start(&common_);
  common_.print = 0;
  common_.error_handler = nullptr;
  common_.final_ll = ll ? 1 : 0;
  // Inertia needs D: only the simplicial factorization offers LDL'.
  if (!ll) common_.supernodal = CHOLMOD_SIMPLICIAL;
  // Merge supernodes of up to twice CHOLMOD's default sizes (4, 16, 48 columns): a dof group is 3
  // columns, so the defaults leave many small dense blocks that BLAS runs slowly. On the main job's
  // states the factorization took 5-16 % less time (bench_kernels --relax, bench/README.md).
  common_.nrelax[0] = 8;
  common_.nrelax[1] = 32;
  common_.nrelax[2] = 96;
  common_.quick_return_if_not_posdef = 1;
  // METIS's nested dissection for every LL', not CHOLMOD's own choice (AMD, and METIS too only where
  // AMD's flops per nonzero of L pass 500): on the main job's states at P/P_o = 0.8-13, where that
  // rule keeps AMD, METIS's factor has 7-15 % fewer nonzeros and factorizes 18-26 % faster, and the
  // first passes from the 59 later starts cost 0.93x (0.87x at P/P_o = 0.5-100; bench/README.md,
  // session 27). Where the rule already takes METIS (denser states, N >= 2000) nothing changes but
  // the AMD analysis saved. CHOLMOD itself keeps AMD for small dense matrices (metis_nswitch).
  if (ll) {
    common_.nmethods = 1;
    common_.method[0].ordering = CHOLMOD_METIS;
  }
}

CholmodCommon::~CholmodCommon() { cholmod_finish(&common_); }

CholmodSparse::CholmodSparse(cholmod_common* c, int n, int nnz) : c_(c) {
  a_ = cholmod_allocate_sparse(n, n, std::max(nnz, 1), 1, 1, 1, CHOLMOD_REAL, c_);
  if (!a_) throw std::bad_alloc();
}

CholmodSparse::~CholmodSparse() { cholmod_free_sparse(&a_, c_); }

CholmodDense::CholmodDense(cholmod_common* c, const Eigen::VectorXd& v) : c_(c) {
  d_ = cholmod_allocate_dense(v.size(), 1, v.size(), CHOLMOD_REAL, c_);
  if (!d_) throw std::bad_alloc();
  std::copy(v.data(), v.data() + v.size(), static_cast<double*>(d_->x));
}

CholmodDense::~CholmodDense() {
  if (d_) cholmod_free_dense(&d_, c_);
}

Eigen::VectorXd CholmodDense::vector() const {
  if (!d_) return {};
  const auto* x = static_cast<const double*>(d_->x);
  return Eigen::Map<const Eigen::VectorXd>(x, static_cast<Eigen::Index>(d_->nrow));
}

CholmodFactor::~CholmodFactor() {
  if (l_) cholmod_free_factor(&l_, c_);
}

bool CholmodFactor::analyze(cholmod_sparse* a) {
  const SerialOpenMP serial;
  if (l_) cholmod_free_factor(&l_, c_);
  ++generation_;
  l_ = cholmod_analyze(a, c_);
  return l_ != nullptr && c_->status >= CHOLMOD_OK;
}

bool CholmodFactor::copy_analysis(const CholmodFactor& other) {
  if (l_) cholmod_free_factor(&l_, c_);
  generation_ = other.generation_;
  if (!other.l_) return false;
  l_ = cholmod_copy_factor(other.l_, c_);
  return l_ != nullptr;
}

FactorStatus CholmodFactor::factorize(cholmod_sparse* a) {
  c_->status = CHOLMOD_OK;
  if (!l_) return FactorStatus::fatal;
  int ok = 0;
  const int* perm = static_cast<const int*>(l_->Perm);
  cholmod_sparse* s = nullptr;
  if (keep_permuted_ && l_->is_super && a->stype > 0 && perm) {
    s = permuted_.of(a, perm, std::max(own_threads_, 1));  // the own factorization's threads, idle here
    if (!s) return FactorStatus::fatal;
  }
  if (s && own_threads_ > 0) {
    // Outside SerialOpenMP, whose max-active-levels 0 would keep the workers' team to one thread.
    // Nothing here enters CHOLMOD's OpenMP regions.
    if (planned_generation_ != generation_) {
      numeric_.plan(l_);
      planned_generation_ = generation_;
    }
    return numeric_.factorize(s, l_, c_, own_threads_);
  }
  const SerialOpenMP serial;
  if (s) {
    // s is permuted already: under the natural ordering CHOLMOD factorizes it as it is. The
    // ordering goes back at once, so that solves still apply the permutation.
    const int ordering = l_->ordering;
    l_->ordering = CHOLMOD_NATURAL;
    ok = cholmod_factorize(s, l_, c_);
    l_->ordering = ordering;
  } else {
    ok = cholmod_factorize(a, l_, c_);
  }
  if (!ok || c_->status < CHOLMOD_OK) return FactorStatus::fatal;
  if (c_->status == CHOLMOD_NOT_POSDEF || l_->minor < l_->n)
    return l_->is_ll ? FactorStatus::not_positive_definite : FactorStatus::zero_pivot;
  return FactorStatus::ok;
}

Eigen::VectorXd CholmodFactor::solve(const Eigen::VectorXd& b, int sys) {
  const SerialOpenMP serial;
  CholmodDense rhs(c_, b);
  CholmodDense x(c_, cholmod_solve(sys, l_, rhs.get(), c_));
  if (!x.get()) return {};
  return x.vector();
}

namespace {

/// Columns [begin, end) of triplets bucketed by column (start, row, value: a counting sort, each
/// column's entries in triplet order): duplicates summed in that order, rows sorted, written from
/// out_row / out_value on; size[c - begin] = the column's entries. slot: n entries, any content.
/// Plain restrict pointers: through vectors the compiler could not tell the outputs from the
/// inputs and reloaded them at every entry (10 % slower than the same loop inlined by hand).
void merge_columns(int begin, int end, const int* __restrict start, const int* __restrict row,
                   const double* __restrict value, int* __restrict slot, int* __restrict out_row,
                   double* __restrict out_value, int* __restrict size) {
  // slot[r] is where row r went in the current column, trusted only if it points at r.
  std::vector<std::pair<int, double>> column;
  for (int c = begin; c < end; ++c) {
    column.clear();
    for (int k = start[c]; k < start[c + 1]; ++k) {
      const int r = row[k];
      if (slot[r] < 0 || slot[r] >= static_cast<int>(column.size()) || column[slot[r]].first != r) {
        slot[r] = static_cast<int>(column.size());
        column.emplace_back(r, value[k]);
      } else {
        column[slot[r]].second += value[k];
      }
    }
    std::sort(column.begin(), column.end());
    for (const auto& [r, v] : column) {
      *out_row++ = r;
      *out_value++ = v;
    }
    size[c - begin] = static_cast<int>(column.size());
  }
}

/// Storage the caller overwrites whole: no zero fill (a few megabytes per Hessian at N = 500).
template <class T>
std::unique_ptr<T[]> uninitialized(std::size_t n) {
  return std::unique_ptr<T[]>(new T[n]);
}

Eigen::SparseMatrix<double> compressed(int n, const std::vector<int>& size) {
  Eigen::SparseMatrix<double> h(n, n);
  int* outer = h.outerIndexPtr();
  outer[0] = 0;
  for (int c = 0; c < n; ++c) outer[c + 1] = outer[c] + size[c];
  h.resizeNonZeros(static_cast<Eigen::Index>(outer[n]));
  return h;
}

/// A counting sort of the triplets by column, then each column's duplicates merged, the passes
/// split into `parts` on as many threads so that every column still sees its triplets in triplet
/// order: part t counts its share of the triplets per column, scatters them behind the parts before
/// it, and merges a range of columns holding about its share of the entries (a rotation's column
/// holds more than a translation's). Any number of parts gives the one-part result bit for bit.
Eigen::SparseMatrix<double> upper_from_triplets_in_parts(const std::vector<Eigen::Triplet<double>>& triplets, int n,
                                                          int parts) {
  // Each part's loops run on local pointers and bounds: through the shared variables of an OpenMP
  // region the compiler reloaded them at every triplet (two threads took longer over a pass than
  // one).
  const Eigen::Triplet<double>* const all = triplets.data();
  std::vector<std::size_t> first_triplet(parts + 1);
  for (int t = 0; t <= parts; ++t) first_triplet[t] = triplets.size() * t / parts;
  std::vector<std::vector<int>> next(parts, std::vector<int>(n, 0));  // per part and column: its next slot
#pragma omp parallel for schedule(static, 1) num_threads(parts) if (parts > 1)
  for (int t = 0; t < parts; ++t) {
    int* const count = next[t].data();
    const Eigen::Triplet<double>* const end = all + first_triplet[t + 1];
    for (const Eigen::Triplet<double>* tr = all + first_triplet[t]; tr != end; ++tr)
      if (tr->row() <= tr->col()) ++count[tr->col()];
  }
  std::vector<int> start(n + 1, 0);
  for (int c = 0; c < n; ++c) {
    int at = start[c];
    for (int t = 0; t < parts; ++t) {
      const int here = next[t][c];
      next[t][c] = at;
      at += here;
    }
    start[c + 1] = at;
  }
  std::vector<int> first_column(parts + 1, n);
  for (int t = 0; t < parts; ++t)
    first_column[t] = static_cast<int>(std::lower_bound(start.begin(), start.end() - 1,
                                                        static_cast<long>(start[n]) * t / parts) - start.begin());
  const auto row = uninitialized<int>(start[n]);
  const auto value = uninitialized<double>(start[n]);
  const auto out_row = uninitialized<int>(start[n]);
  const auto out_value = uninitialized<double>(start[n]);
  std::vector<int> size(n);
#pragma omp parallel num_threads(parts) if (parts > 1)
  {
#pragma omp for schedule(static, 1)
    for (int t = 0; t < parts; ++t) {
      int* const mine = next[t].data();
      int* const rows = row.get();
      double* const values = value.get();
      const Eigen::Triplet<double>* const end = all + first_triplet[t + 1];
      for (const Eigen::Triplet<double>* tr = all + first_triplet[t]; tr != end; ++tr) {
        if (tr->row() > tr->col()) continue;
        const int at = mine[tr->col()]++;
        rows[at] = tr->row();
        values[at] = tr->value();
      }
    }
#pragma omp for schedule(static, 1)
    for (int t = 0; t < parts; ++t) {
      // Each part writes its columns' merged entries from where its first column's entries began:
      // merging never lengthens a column, so the parts cannot overlap.
      std::vector<int> slot(n, -1);
      const int begin = first_column[t], end = first_column[t + 1];
      merge_columns(begin, end, start.data(), row.get(), value.get(), slot.data(), out_row.get() + start[begin],
                    out_value.get() + start[begin], size.data() + begin);
    }
  }
  Eigen::SparseMatrix<double> h = compressed(n, size);
#pragma omp parallel for schedule(static, 1) num_threads(parts) if (parts > 1)
  for (int t = 0; t < parts; ++t) {
    const int from = start[first_column[t]], at = h.outerIndexPtr()[first_column[t]];
    const int count = h.outerIndexPtr()[first_column[t + 1]] - at;
    std::copy(out_row.get() + from, out_row.get() + from + count, h.innerIndexPtr() + at);
    std::copy(out_value.get() + from, out_value.get() + from + count, h.valuePtr() + at);
  }
  return h;
}

}  // namespace

Eigen::SparseMatrix<double> upper_from_triplets(const std::vector<Eigen::Triplet<double>>& triplets, int n,
                                                int threads) {
  // Below a few thousand triplets a parallel region costs more than it saves.
  constexpr std::size_t kParallelFrom = 4096;
  const bool parallel = threads > 1 && triplets.size() >= kParallelFrom && n >= threads;
  return upper_from_triplets_in_parts(triplets, n, parallel ? threads : 1);
}

bool UpperBlockMatrix::update_pattern(const Eigen::SparseMatrix<double>& h, const std::vector<int>& group,
                                      const std::vector<std::pair<int, int>>& reserved) {
  const int n = static_cast<int>(h.cols());
  const int n_groups = n > 0 ? group.back() + 1 : 0;
  // Called at every Newton iteration: the per-group lists are kept from call to call (their
  // allocations were a visible share of a pass's malloc and free).
  std::vector<std::vector<int>>& rows = scratch_rows_;
  rows.resize(n_groups);
  std::vector<int> seen(n_groups, -1);
  for (int g = 0; g < n_groups; ++g) {
    rows[g].clear();
    rows[g].push_back(g);  // the diagonal block always, so the shift has somewhere to go
    seen[g] = g;
  }
  for (int c = 0; c < n; ++c) {
    const int gc = group[c];
    for (Eigen::SparseMatrix<double>::InnerIterator it(h, c); it; ++it) {
      const int gr = group[it.row()];
      if (gr > gc || seen[gr] == gc) continue;
      seen[gr] = gc;
      rows[gc].push_back(gr);
    }
  }
  for (auto [gr, gc] : reserved) {
    if (gr > gc) std::swap(gr, gc);
    rows[gc].push_back(gr);
  }
  for (auto& r : rows) {
    std::sort(r.begin(), r.end());
    r.erase(std::unique(r.begin(), r.end()), r.end());
  }
  if (a_ && group == group_) {
    // Contacts open and close from one iteration to the next: a pattern that only grows keeps
    // the symbolic analysis, as long as the blocks held for absent contacts stay few.
    std::size_t needed = 0, held = 0;
    bool covered = true;  // the kept pattern holds every block h needs: the union is the kept one
    for (int g = 0; g < n_groups; ++g) {
      needed += rows[g].size();
      held += group_rows_[g].size();
      covered = covered && std::includes(group_rows_[g].begin(), group_rows_[g].end(), rows[g].begin(), rows[g].end());
    }
    if (covered && static_cast<double>(held) <= kPatternSlack * static_cast<double>(needed)) return false;
    std::size_t merged = 0;
    std::vector<std::vector<int>> both(n_groups);
    for (int g = 0; g < n_groups; ++g) {
      std::set_union(rows[g].begin(), rows[g].end(), group_rows_[g].begin(), group_rows_[g].end(),
                     std::back_inserter(both[g]));
      merged += both[g].size();
    }
    if (static_cast<double>(merged) <= kPatternSlack * static_cast<double>(needed)) rows = std::move(both);
  }

  group_rows_.swap(rows);  // rows keeps the old lists' allocations for the next call
  group_ = group;
  std::vector<int> first(n_groups + 1, n);
  for (int d = n - 1; d >= 0; --d) first[group[d]] = d;
  for (int g = n_groups - 1; g >= 0; --g) first[g] = std::min(first[g], first[g + 1]);
  long nnz = 0;
  for (int c = 0; c < n; ++c)
    for (int gr : group_rows_[group[c]]) nnz += (gr == group[c]) ? c - first[gr] + 1 : first[gr + 1] - first[gr];
  a_ = std::make_unique<CholmodSparse>(c_, n, static_cast<int>(nnz));
  int* ap = a_->col();
  int* ai = a_->row();
  int k = 0;
  for (int c = 0; c < n; ++c) {
    ap[c] = k;
    for (int gr : group_rows_[group[c]]) {
      const int last = (gr == group[c]) ? c + 1 : first[gr + 1];
      for (int r = first[gr]; r < last; ++r) ai[k++] = r;
    }
  }
  ap[n] = k;
  return true;
}

void UpperBlockMatrix::fill(const Eigen::SparseMatrix<double>& h, const Eigen::VectorXd& scale,
                            const std::vector<char>& pinned, const Eigen::VectorXd& diag_add) {
  fill_upper(a_->get(), h, scale, pinned, diag_add, threads_);
}

void fill_upper(cholmod_sparse* a, const Eigen::SparseMatrix<double>& h, const Eigen::VectorXd& scale,
                const std::vector<char>& pinned, const Eigen::VectorXd& diag_add, int threads) {
  const int n = static_cast<int>(h.cols());
  const int* ap = static_cast<const int*>(a->p);
  const int* ai = static_cast<const int*>(a->i);
  double* ax = static_cast<double*>(a->x);
  auto is_pinned = [&](int d) { return !pinned.empty() && pinned[d]; };
  auto s = [&](int d) { return scale.size() > 0 ? scale[d] : 1.0; };
  threads = std::max(threads, 1);
  // Each column's entries are written by one thread alone, with the same arithmetic on any count.
#pragma omp parallel for num_threads(threads) schedule(static) if (threads > 1)
  for (int c = 0; c < n; ++c) {
    std::fill(ax + ap[c], ax + ap[c + 1], 0.0);
    double& diag = ax[ap[c + 1] - 1];  // rows are sorted and end at the diagonal
    if (is_pinned(c)) {
      diag = 1.0;
      continue;
    }
    // Both columns' rows are sorted and the pattern's hold h's: one walk down the pattern's column,
    // instead of a binary search per entry (2.5 % of a Newton pass, `perf`).
    const int *pos = ai + ap[c], *end = ai + ap[c + 1];
    for (Eigen::SparseMatrix<double>::InnerIterator it(h, c); it; ++it) {
      const int r = static_cast<int>(it.row());
      if (r > c) break;
      if (is_pinned(r)) continue;
      while (pos + 1 < end && *pos < r) ++pos;
      ax[pos - ai] += s(r) * s(c) * it.value();
    }
    if (diag_add.size() > 0) diag += diag_add[c];
  }
}

}  // namespace oedo::detail
