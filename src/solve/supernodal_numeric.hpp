#pragma once
// A supernodal LL' numeric factorization on CHOLMOD's symbolic analysis, whose independent
// subtrees of supernodes several threads factorize at once.
//
// CHOLMOD 3 parallelizes a supernodal factorization only inside BLAS, whose blocks are too small
// here (two BLAS threads made it slower: bench/README.md, session 29), so a Newton pass on two
// threads ran 1.05x faster per iteration than on one (session 28). The supernodal elimination tree
// leaves room for more: at the main job's snapshot 45 its longest chain from a leaf to the root
// holds 64 % of the factorization's flops (each supernode counted with the update it sends), at
// snapshot 20 50 %.
//
// The algorithm is CHOLMOD's own (left-looking): a supernode gathers its columns of A, subtracts the
// update of each descendant that has rows in its columns (dsyrk and dgemm), factorizes its diagonal
// block (dpotrf) and solves for the rows below it (dtrsm). Here the descendants updating each
// supernode are listed once per analysis, in ascending order, and applied in that order: a
// supernode's values depend on its descendants' final values alone, never on which thread ran what
// when, so the factor is the same bit for bit on any number of threads. It is not CHOLMOD's bits
// (the order of the updates differs), and CHOLMOD's solves use it as their own. The workers are an
// OpenMP team, the one the energy terms run on.
#include <cholmod.h>

#include <vector>

namespace oedo::detail {

enum class FactorStatus;

class SupernodalNumeric {
 public:
  /// Lists, for L's supernodal symbolic structure (cholmod_analyze's), which descendants update
  /// each supernode. Needed again after every analysis.
  void plan(const cholmod_factor* L);

  /// L = chol(lower) in place of CHOLMOD's numeric factorization: lower = tril(P A P') for the
  /// pattern L was analysed for (columns sorted, as permuted_lower.hpp builds it). L's values are
  /// allocated here if L is still symbolic. Not positive definite: L->minor = the first failed
  /// column found (with threads >= 2 not always the first in column order).
  FactorStatus factorize(const cholmod_sparse* lower, cholmod_factor* L, cholmod_common* c, int threads);

 private:
  struct Update {
    int d;      ///< the descendant supernode
    int first;  ///< its first row (index into L->s) inside this supernode's columns
    int last;   ///< one past its last row there
  };
  /// Returns 0, or 1 + the failed column of its diagonal block.
  int factorize_supernode(int s, const cholmod_sparse* lower, cholmod_factor* L, std::vector<int>& map,
                          std::vector<double>& work) const;

  std::vector<std::vector<Update>> updates_;
  std::vector<int> parent_;    ///< -1 at a root
  std::vector<int> children_;  ///< per supernode
  std::vector<int> super_;     ///< the supernodes' first columns, as planned for
  std::size_t work_size_ = 0;  ///< the largest update block, in doubles
  std::vector<std::vector<int>> maps_;      ///< per worker: row -> position in the current supernode
  std::vector<std::vector<double>> works_;  ///< per worker: the update block
};

}  // namespace oedo::detail
