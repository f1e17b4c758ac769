#pragma once
// The matrix CHOLMOD's supernodal factorization works on, kept from one factorization to the next.
//
// Given an upper triangle A and its analysis, cholmod_factorize builds tril(P A P') afresh at every
// call (cholmod_transpose_sym: pattern and values, 3.0 % of the main job, 2.2 % of an N = 2000
// pass; bench/README.md, session 28), although the pattern, and so where each entry goes, only
// changes with the analysis. Here that pattern and the map from A's entries to it are built once
// per pattern of A; a factorization then copies A's values through the map and hands CHOLMOD the
// permuted lower triangle under the natural ordering, the input it factorizes as it is. The same
// entries in the same sorted order as CHOLMOD's own transpose, so the factor is the same bit for bit.
#include <cholmod.h>

#include <vector>

namespace oedo::detail {

class PermutedLower {
 public:
  explicit PermutedLower(cholmod_common* c) : c_(c) {}
  ~PermutedLower();
  PermutedLower(const PermutedLower&) = delete;
  PermutedLower& operator=(const PermutedLower&) = delete;

  /// tril(P A P') of a (square, upper: stype > 0, packed, sorted), (P A P')(i, j) = A(perm[i], perm[j]),
  /// with a's values; its pattern is rebuilt when a's pattern or perm differ from the last call's.
  /// nullptr if CHOLMOD could not allocate it. Owned here, valid until the next call. The values
  /// are copied on `threads` threads (each entry by one).
  cholmod_sparse* of(const cholmod_sparse* a, const int* perm, int threads = 1);

  /// Pattern rebuilds so far (a test that the pattern is kept).
  int builds() const { return builds_; }

 private:
  bool same_input(const cholmod_sparse* a, const int* perm) const;
  bool build(const cholmod_sparse* a, const int* perm);

  cholmod_common* c_;
  cholmod_sparse* lower_ = nullptr;
  std::vector<int> target_;             ///< a's k-th entry goes to lower_'s target_[k]
  std::vector<int> col_, row_, perm_;   ///< the input the pattern was built for
  int builds_ = 0;
};

}  // namespace oedo::detail
