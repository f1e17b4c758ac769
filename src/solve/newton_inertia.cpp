// Certification of a stationary point: the inertia of the Jacobi-scaled Hessian about +-shift,
// counted from the signs of D in CHOLMOD's simplicial LDL^T (Sylvester's law of inertia), and a
// direction of negative curvature read off the same factor. The scaling makes the threshold
// relative to each dof's own stiffness, so a stiff barrier elsewhere cannot hide a soft saddle.
// A supernodal LL^T of S H S + shift I goes first: where it exists there is no eigenvalue below
// -shift (the usual outcome at a minimum), and it costs a tenth of a simplicial LDL^T. Where all
// classes are counted, one of S H S - shift I follows: where that exists too, nothing is near zero.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "certification.hpp"
#include "cholmod_wrap.hpp"
#include "oedo/solve/newton.hpp"

namespace oedo {
namespace {

struct Pivots {
  detail::FactorStatus status = detail::FactorStatus::ok;
  int negative = 0;
  int most_negative = -1;  ///< column of L (permuted order) with the smallest D
};

Pivots count_pivots(detail::CholmodFactor& factor, detail::UpperBlockMatrix& a) {
  Pivots p;
  p.status = factor.factorize(a.get());
  if (p.status != detail::FactorStatus::ok) return p;
  const cholmod_factor* l = factor.get();
  const int* lp = static_cast<const int*>(l->p);
  const double* lx = static_cast<const double*>(l->x);
  double smallest = 0.0;
  for (std::size_t j = 0; j < l->n; ++j) {
    const double d = lx[lp[j]];  // simplicial LDL': D(j,j) leads column j
    if (d < 0.0) {
      ++p.negative;
      if (d < smallest) {
        smallest = d;
        p.most_negative = static_cast<int>(j);
      }
    }
  }
  return p;
}

/// One CHOLMOD factorization set-up on the pattern of H, analysed once: ll = true for a supernodal
/// LL', false for the simplicial LDL' whose pivots count the inertia.
struct Factorization {
  Factorization(bool ll, const Eigen::SparseMatrix<double>& hessian, const std::vector<int>& group)
      : common(ll), matrix(common.get()), factor(common.get()) {
    matrix.update_pattern(hessian, group);
    analyzed = factor.analyze(matrix.get());
  }
  detail::CholmodCommon common;
  detail::UpperBlockMatrix matrix;
  detail::CholmodFactor factor;
  bool analyzed = false;
};

}  // namespace

namespace detail {

Eigen::VectorXd inertia_scale(const Eigen::SparseMatrix<double>& hessian, const std::vector<char>& pinned,
                              double floor) {
  const int n = static_cast<int>(hessian.rows());
  Eigen::VectorXd diag(n);
  std::vector<double> nonzero;
  for (int d = 0; d < n; ++d) {
    diag[d] = std::abs(hessian.coeff(d, d));
    if ((pinned.empty() || !pinned[d]) && diag[d] > 0.0) nonzero.push_back(diag[d]);
  }
  double typical = 1.0;
  if (!nonzero.empty()) {
    auto mid = nonzero.begin() + nonzero.size() / 2;
    std::nth_element(nonzero.begin(), mid, nonzero.end());
    typical = *mid;
  }
  // Round-off in H is absolute (of order u times the typical stiffness): scaling a dof by its own
  // diagonal when that is itself round-off would turn noise into eigenvalues of order one.
  Eigen::VectorXd scale(n);
  for (int d = 0; d < n; ++d) scale[d] = 1.0 / std::sqrt(std::max(diag[d], floor * typical));
  return scale;
}

std::string all_counts_message(const Inertia& in, double shift) {
  return fmt::format("{} negative, {} near-zero, {} positive eigenvalues (Jacobi scale, threshold {:.3g})", in.negative,
                     in.near_zero, in.positive, shift);
}

std::string no_negative_eigenvalue_message(double shift) {
  return fmt::format("no negative eigenvalue (Jacobi scale, threshold {:.3g}; near-zero ones not counted)", shift);
}

}  // namespace detail

Inertia hessian_inertia(const Eigen::SparseMatrix<double>& hessian, double shift, const std::vector<char>& pinned,
                        double floor, Eigen::VectorXd* negative_direction, InertiaCount count) {
  Inertia out;
  const int n = static_cast<int>(hessian.rows());
  if (hessian.cols() != n || (!pinned.empty() && static_cast<int>(pinned.size()) != n) || !(shift > 0.0) ||
      shift >= 1.0 || !(floor > 0.0)) {
    out.message = "hessian_inertia: needs a square matrix, one pin flag per row, 0 < shift < 1 and floor > 0";
    return out;
  }
  for (Eigen::Index k = 0; k < hessian.nonZeros(); ++k)
    if (!std::isfinite(hessian.valuePtr()[k])) {
      out.message = "hessian_inertia: the matrix holds a non-finite entry";  // NaN pivots count as positive
      return out;
    }
  auto is_pinned = [&](int d) { return !pinned.empty() && pinned[d]; };
  int n_pinned = 0;
  for (char p : pinned) n_pinned += p ? 1 : 0;
  const Eigen::VectorXd scale = detail::inertia_scale(hessian, pinned, floor);
  std::vector<int> group(n);
  for (int d = 0; d < n; ++d) group[d] = d;

  // S H S + shift I positive definite <=> no eigenvalue of S H S below -shift; S H S - shift I
  // positive definite <=> none below +shift either, so none near zero. The second LL' settles the
  // usual minimum (no near-zero mode) at a tenth of the simplicial LDL' that would count them.
  bool no_negative = false, no_near_zero = false;
  {
    Factorization ll(true, hessian, group);
    if (!ll.analyzed) {
      out.message = "hessian_inertia: CHOLMOD analysis failed";
      return out;
    }
    auto positive_definite = [&](double sigma, bool& result) {
      ll.matrix.fill(hessian, scale, pinned, Eigen::VectorXd::Constant(n, sigma));
      const detail::FactorStatus status = ll.factor.factorize(ll.matrix.get());
      result = status == detail::FactorStatus::ok;
      return status != detail::FactorStatus::fatal;
    };
    if (!positive_definite(shift, no_negative) ||
        (no_negative && count == InertiaCount::all && !positive_definite(-shift, no_near_zero))) {
      out.message = "hessian_inertia: CHOLMOD LL' factorization failed";
      return out;
    }
  }
  if (no_negative && count == InertiaCount::negative) {
    out.ok = true;
    out.negative = 0;
    out.message = detail::no_negative_eigenvalue_message(shift);
    return out;
  }
  if (no_near_zero) {
    out.ok = true;
    out.negative = 0;
    out.near_zero = 0;
    out.positive = n - n_pinned;
    out.message = detail::all_counts_message(out, shift);
    return out;
  }

  Factorization ldl(false, hessian, group);
  if (!ldl.analyzed) {
    out.message = "hessian_inertia: CHOLMOD analysis failed";
    return out;
  }
  detail::UpperBlockMatrix& a = ldl.matrix;
  detail::CholmodFactor& factor = ldl.factor;
  // An exact zero pivot (the shift landing on an eigenvalue) stops the LDL^T; nudge the shift.
  auto factor_at = [&](double sigma, Pivots& p) {
    for (int attempt = 0; attempt < 4; ++attempt, sigma *= 1.0 + 1e-6) {
      a.fill(hessian, scale, pinned, Eigen::VectorXd::Constant(n, sigma));
      p = count_pivots(factor, a);
      if (p.status != detail::FactorStatus::zero_pivot) break;
    }
    return p.status == detail::FactorStatus::ok;
  };

  // The negative pivots of S H S + shift I count the eigenvalues below -shift (none where the LL'
  // existed); those of S H S - shift I the ones below +shift.
  Pivots below, negative;
  // The +shift factor goes last: the negative direction is read off it.
  const bool factored = (count == InertiaCount::negative || factor_at(-shift, below)) &&
                        (no_negative || factor_at(shift, negative));
  if (!factored) {
    out.message = "hessian_inertia: CHOLMOD LDL' factorization failed";
    return out;
  }
  out.ok = true;
  out.negative = negative.negative;
  if (count == InertiaCount::all) {
    out.near_zero = below.negative - negative.negative;
    out.positive = n - n_pinned - below.negative;
    out.message = detail::all_counts_message(out, shift);
  } else {
    out.message = fmt::format("{} negative eigenvalues (Jacobi scale, threshold {:.3g}; near-zero ones not counted)",
                              out.negative, shift);
  }

  if (negative_direction && negative.negative > 0) {
    // v^T (S H S + shift I) v = D_kk < 0 for v = P^T L^-T e_k.
    Eigen::VectorXd e = Eigen::VectorXd::Zero(n);
    e[negative.most_negative] = 1.0;
    Eigen::VectorXd w = factor.solve(e, CHOLMOD_Lt);
    Eigen::VectorXd v = w.size() == n ? factor.solve(w, CHOLMOD_Pt) : Eigen::VectorXd();
    if (v.size() == n) {
      for (int d = 0; d < n; ++d) v[d] = is_pinned(d) ? 0.0 : scale[d] * v[d];
      *negative_direction = v;
    } else {
      negative_direction->resize(0);
    }
  }
  return out;
}

}  // namespace oedo
