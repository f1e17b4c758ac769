#pragma once
// RAII ownership of CHOLMOD's common, sparse, factor and dense objects (int indices), and the
// one upper-triangular matrix the Newton solver factorizes: a block sparsity pattern over dof
// groups, kept while the groups that interact stay the same, so the symbolic analysis can be reused.
#include <cholmod.h>

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <memory>
#include <utility>
#include <vector>

#include "permuted_lower.hpp"
#include "supernodal_numeric.hpp"

namespace oedo::detail {

class CholmodCommon {
 public:
  /// ll: factorize as LL' (fails on a non-positive pivot); else simplicial LDL' (fails only on an
  /// exact zero pivot), which the inertia count needs.
  explicit CholmodCommon(bool ll);
  ~CholmodCommon();
  CholmodCommon(const CholmodCommon&) = delete;
  CholmodCommon& operator=(const CholmodCommon&) = delete;
  cholmod_common* get() { return &common_; }

 private:
  cholmod_common common_;
};

class CholmodSparse {
 public:
  CholmodSparse(cholmod_common* c, int n, int nnz);  ///< square, upper (stype 1), sorted, packed
  ~CholmodSparse();
  CholmodSparse(const CholmodSparse&) = delete;
  CholmodSparse& operator=(const CholmodSparse&) = delete;
  cholmod_sparse* get() { return a_; }
  int* col() { return static_cast<int*>(a_->p); }
  int* row() { return static_cast<int*>(a_->i); }
  double* value() { return static_cast<double*>(a_->x); }

 private:
  cholmod_common* c_;
  cholmod_sparse* a_ = nullptr;
};

class CholmodDense {
 public:
  CholmodDense(cholmod_common* c, const Eigen::VectorXd& v);  ///< a copy of v as one column
  CholmodDense(cholmod_common* c, cholmod_dense* owned) : c_(c), d_(owned) {}
  ~CholmodDense();
  CholmodDense(const CholmodDense&) = delete;
  CholmodDense& operator=(const CholmodDense&) = delete;
  cholmod_dense* get() { return d_; }
  Eigen::VectorXd vector() const;

 private:
  cholmod_common* c_;
  cholmod_dense* d_ = nullptr;
};

enum class FactorStatus { ok, not_positive_definite, zero_pivot, fatal };

class CholmodFactor {
 public:
  explicit CholmodFactor(cholmod_common* c) : c_(c), permuted_(c) {}
  ~CholmodFactor();
  CholmodFactor(const CholmodFactor&) = delete;
  CholmodFactor& operator=(const CholmodFactor&) = delete;

  /// Symbolic analysis (fill-reducing ordering, elimination tree) of a's pattern.
  bool analyze(cholmod_sparse* a);
  bool analyzed() const { return l_ != nullptr; }
  /// This factor becomes a copy of other's (its analysis, and its numeric values if any), under
  /// this factor's common: the same ordering without a second analysis.
  bool copy_analysis(const CholmodFactor& other);
  /// Counts the analyses (and copies of one): equal generations share an analysis.
  long generation() const { return generation_; }
  /// Numeric factorization of a (same pattern as analyzed). CHOLMOD returns TRUE on a matrix that
  /// is not positive definite, so the status and L->minor are checked here.
  /// A supernodal factor of an upper triangle is computed from tril(P A P') kept between calls
  /// (permuted_lower.hpp), the same bits as CHOLMOD's own transpose; false: CHOLMOD's (to compare).
  FactorStatus factorize(cholmod_sparse* a);
  void keep_permuted_lower(bool on) { keep_permuted_ = on; }
  /// threads > 0: a supernodal factor's numeric factorization by oedo's own (supernodal_numeric.hpp)
  /// on that many threads, the same bits on any number; 0: CHOLMOD's (the default). Needs the kept
  /// permuted lower triangle; a simplicial analysis stays CHOLMOD's.
  void use_own_numeric(int threads) { own_threads_ = threads; }
  /// The own numeric factorization's panels (SupernodalNumeric::set_panel_width), for benchmarks and tests.
  void set_panel_width(int width) {
    numeric_.set_panel_width(width);
    planned_generation_ = -1;
  }
  int permuted_lower_builds() const { return permuted_.builds(); }
  /// x = A^-1 b with the last successful factorization; sys another CHOLMOD_* system if needed.
  Eigen::VectorXd solve(const Eigen::VectorXd& b, int sys = CHOLMOD_A);
  cholmod_factor* get() { return l_; }
  int status() const { return c_->status; }  ///< CHOLMOD's status after the last call

 private:
  cholmod_common* c_;
  cholmod_factor* l_ = nullptr;
  long generation_ = 0;
  PermutedLower permuted_;
  bool keep_permuted_ = true;
  SupernodalNumeric numeric_;
  int own_threads_ = 0;
  long planned_generation_ = -1;  ///< the analysis numeric_ was planned for
};

/// Sums the triplets on and above the diagonal (all of an Evaluation's) into a compressed n x n
/// upper triangle (rows sorted); any below it are skipped. Use it through
/// selfadjointView<Eigen::Upper>(). Duplicates are summed in triplet order, so the result is the
/// same bit for bit on any number of threads.
Eigen::SparseMatrix<double> upper_from_triplets(const std::vector<Eigen::Triplet<double>>& triplets, int n,
                                                int threads = 1);

/// The upper triangle of a symmetric n x n matrix, stored for CHOLMOD, whose pattern is the union
/// of full blocks between dof groups (a sphere's translation, its rotation, a wall, the box) that
/// share any nonzero: values may come and go inside a block without changing the pattern.
class UpperBlockMatrix {
 public:
  explicit UpperBlockMatrix(cholmod_common* c) : c_(c) {}

  /// h: the upper triangle is read, the lower ignored. group[d] = group of dof d, nondecreasing in
  /// d. The pattern covers h's and grows by the blocks h adds, while it holds at most kPatternSlack
  /// times the blocks h needs (else it is rebuilt to fit h). Returns true if the pattern changed
  /// (or was built for the first time): a new symbolic analysis is then needed. `reserved`: blocks
  /// (group, group) the pattern holds whether or not h fills them (contacts about to close).
  bool update_pattern(const Eigen::SparseMatrix<double>& h, const std::vector<int>& group,
                      const std::vector<std::pair<int, int>>& reserved = {});
  static constexpr double kPatternSlack = 1.25;

  /// A = S H S on unpinned rows and columns (S = diag(scale), or 1 if scale is empty), 1 on the
  /// diagonal of pinned ones, plus diag_add on the diagonal of unpinned ones.
  void fill(const Eigen::SparseMatrix<double>& h, const Eigen::VectorXd& scale,
            const std::vector<char>& pinned, const Eigen::VectorXd& diag_add);
  /// fill's columns on that many threads (the same values on any count).
  void set_threads(int threads) { threads_ = threads > 1 ? threads : 1; }

  cholmod_sparse* get() { return a_ ? a_->get() : nullptr; }
  const cholmod_sparse* get() const { return a_ ? a_->get() : nullptr; }

 private:
  cholmod_common* c_;
  std::vector<std::vector<int>> group_rows_;  ///< per group, the groups <= it that it touches
  std::vector<std::vector<int>> scratch_rows_;  ///< update_pattern's lists, kept for their allocations
  std::vector<int> group_;
  std::unique_ptr<CholmodSparse> a_;
  int threads_ = 1;
};

/// UpperBlockMatrix::fill into any matrix of that class's layout (a copy of its pattern).
void fill_upper(cholmod_sparse* a, const Eigen::SparseMatrix<double>& h, const Eigen::VectorXd& scale,
                const std::vector<char>& pinned, const Eigen::VectorXd& diag_add, int threads = 1);

}  // namespace oedo::detail
