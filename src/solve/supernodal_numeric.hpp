#pragma once
// A supernodal LL' numeric factorization on CHOLMOD's symbolic analysis, which several threads run
// at once: independent subtrees of supernodes, and the panels of one wide supernode.
//
// CHOLMOD 3 parallelizes a supernodal factorization only inside BLAS, whose blocks are too small
// here (two BLAS threads made it slower: bench/README.md, session 29), so a Newton pass on two
// threads ran 1.05x faster per iteration than on one (session 28). Independent subtrees alone gave
// 1.1-1.2x (session 29): the supernodes at the top of the tree, which run one at a time, hold 75-85 %
// of the flops at N = 500. So a supernode of at least 2 w columns is cut into panels of w to 2 w - 1
// columns, and the panels are the unit of work.
//
// The algorithm is CHOLMOD's own (left-looking) between supernodes: a panel gathers its columns of
// A and subtracts the update of each descendant supernode with rows in its columns (dsyrk, dgemm).
// Inside a supernode it is right-looking: each panel then subtracts the update of every earlier
// panel of its supernode, factorizes its diagonal block (dpotrf) and solves for the rows below it
// (dtrsm). The updates a panel receives are listed once per analysis and applied in a fixed order
// (descendants ascending, then its own supernode's earlier panels ascending): its values depend on
// its inputs' final values alone, never on which thread ran what when, so the factor is the same
// bit for bit on any number of threads. It is not CHOLMOD's bits (the order of the sums differs),
// and CHOLMOD's solves use it as their own. The workers are an OpenMP team, the one the energy terms
// run on.
#include <cholmod.h>

#include <cstddef>
#include <vector>

namespace oedo::detail {

enum class FactorStatus;

class SupernodalNumeric {
 public:
  /// Supernodes of at least twice this many columns are factorized in panels of width
  /// [width, 2 width), so that several threads can share one (see the top of the file).
  static constexpr int default_panel_width = 64;
  /// Takes effect at the next plan; the bits depend on it, not on the threads.
  void set_panel_width(int width) { panel_width_ = width < 1 ? 1 : width; }

  /// Lists, for L's supernodal symbolic structure (cholmod_analyze's), which descendants update
  /// each panel. Needed again after every analysis.
  void plan(const cholmod_factor* L);

  /// L = chol(lower) in place of CHOLMOD's numeric factorization: lower = tril(P A P') for the
  /// pattern L was analysed for (columns sorted, as permuted_lower.hpp builds it). L's values are
  /// allocated here if L is still symbolic. Not positive definite: L->minor = the first failed
  /// column found (with threads >= 2 not always the first in column order).
  FactorStatus factorize(const cholmod_sparse* lower, cholmod_factor* L, cholmod_common* c, int threads);

 private:
  struct Update {
    int d;      ///< the descendant supernode
    int first;  ///< its first row (index into L->s) inside this panel's columns
    int last;   ///< one past its last row there
  };
  struct Workspace {
    std::vector<int> map;      ///< row -> position in the current supernode
    std::vector<double> work;  ///< one update block
  };
  /// A panel's work in the fixed order that makes its bits: A's columns and every descendant's
  /// update (stage 0), then each earlier panel of its own supernode (stages 1 ... its index), then
  /// its own diagonal block and the rows below it (the last stage).
  int stages(int g) const { return g - panel_begin_[panel_super_[g]] + 2; }
  /// Where a panel lies in its supernode's block of L (column-major, nsrow x nscol).
  struct PanelBlock {
    double* supernode;  ///< the supernode's block
    int ld;             ///< its rows (nsrow), the leading dimension
    int offset;         ///< the panel's first column inside the supernode, and its diagonal's row
    int width;          ///< the panel's columns
    double* column(int j) const { return supernode + static_cast<std::size_t>(j) * ld; }
    double* diagonal() const { return column(offset) + offset; }
    int rows_from_diagonal() const { return ld - offset; }
  };
  PanelBlock panel_block(int g, cholmod_factor* L) const;
  /// Runs stage k of panel g: returns 0, or 1 + the failed column of the panel's diagonal block.
  int run_stage(int g, int k, const cholmod_sparse* lower, cholmod_factor* L, Workspace& w) const;
  void gather_and_update(int g, const cholmod_sparse* lower, cholmod_factor* L, Workspace& w) const;
  void update_from_panel(int p, int g, cholmod_factor* L) const;
  int factorize_panel(int g, cholmod_factor* L) const;
  void factorize_in_parallel(const cholmod_sparse* lower, cholmod_factor* L, int workers, int& failed);

  int panel_width_ = default_panel_width;
  std::vector<int> super_;                    ///< the supernodes' first columns, as planned for
  std::vector<int> parent_;                   ///< per supernode: -1 at a root
  std::vector<int> children_;                 ///< per supernode
  std::vector<int> panel_begin_;              ///< per supernode: its first panel (one more entry: the count)
  std::vector<int> panel_first_;              ///< per panel: its first column (one more entry: n)
  std::vector<int> panel_super_;              ///< per panel: its supernode
  std::vector<std::vector<Update>> updates_;  ///< per panel, in ascending order of descendant
  std::size_t work_size_ = 0;                 ///< the largest update block, in doubles
  std::vector<Workspace> workspaces_;         ///< per worker, kept from call to call
};

}  // namespace oedo::detail
