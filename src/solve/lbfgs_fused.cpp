// oedo's own L-BFGS driver for an LbfgsRun (lbfgs_run.hpp): LBFGSpp's algorithm as
// run_with_lbfgspp runs it (the two-loop recursion, H0 = (s'y / y'y) I from the newest pair, its
// backtracking line search to the Wolfe conditions with the same constants, trial steps and
// failures), with fewer and cheaper passes over the n-vectors.
//
// Why not LBFGSpp itself: on 4000 frictionless spheres near jamming (bench/peer) an iteration
// costs about 0.25 ms, and LBFGSpp's separate dot, axpy, copy and scaling passes over 12000-vectors
// took 31 % of a run (perf, session 24: apply_Hv 12 %, its dot products 8 %, the solver loop 9 %,
// add_correction 3 %). Here the recursion runs on dot products alone (PairRing::direction), as in
// L-BFGS-B's compact form and VL-BFGS: per iteration one pass forms the new pair, the curvature
// test's g'd and W'g (W the 2m stored vectors), and one more forms the direction W v - gamma g, its
// first trial point and g'd. That is 2m + 4 dot products and 2m axpys of n-vectors, without the
// copies. An evaluation there costs 1.12x less than on LBFGSpp; a first version that fused the
// two-loop's passes pairwise gained 1.05x (bench/README.md, session 24).
//
// It works in the LbfgsObjective's u directly: the first trial is the unit steepest-descent step
// in u, which is LBFGSpp's first trial (a unit length along -g) in run_with_lbfgspp's w = u / |g(0)|,
// and every later direction is invariant under that scale. The iterates agree with LBFGSpp's up to
// rounding (tests/solve/test_lbfgs_fused.cpp), not bit for bit.
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <memory>
#include <new>
#include <type_traits>
#include <vector>

#include "lbfgs_run.hpp"

namespace oedo::detail {
namespace {

// LBFGSpp's LBFGSParam defaults, which run_with_lbfgspp keeps.
constexpr double kSufficientDecrease = 1e-4;  // ftol
constexpr double kCurvature = 0.9;            // wolfe
constexpr int kMaxTrials = 20;                // max_linesearch
// Where LBFGSpp's search would give up with a bracket known (a step too short for the curvature
// condition below one too long for sufficient decrease), bisection of the bracket goes on for this
// many trials (the weak-Wolfe bisection of Lewis and Overton). Near the hard limit the acceptable
// steps can lie in a window narrower than the factors' 2.1 x 0.5 = 1.05 creep per grow-and-shrink:
// on studies/extremes' pressure_1e5 (N = 16, P/P_o = 1e3-1e5) every one of 30 runs per step ended
// there, at relative residuals of 30-303. Searches that end within kMaxTrials are LBFGSpp's.
constexpr int kBisectionTrials = 30;
constexpr double kMinStep = 1e-20, kMaxStep = 1e20;
// LineSearchBacktracking's factors.
constexpr double kShrink = 0.5, kGrow = 2.1;

using Vector = Eigen::VectorXd;

/// Vectors are swept in chunks that stay in the L1 cache between the operations of one pass (at
/// most 15 vectors of 2 KiB), each operation on a chunk being one of Eigen's vectorized loops; the
/// sums are taken per chunk in a fixed order, so that a run repeats bit for bit. 512 was no
/// different within this machine's noise.
constexpr Eigen::Index kChunk = 256;

/// The sum over chunks of what body(start, length) returns (a double or a std::array of them).
template <class Body>
auto over_chunks(Eigen::Index n, Body&& body) {
  using Sums = decltype(body(Eigen::Index{0}, Eigen::Index{0}));
  Sums total{};
  for (Eigen::Index b = 0; b < n; b += kChunk) {
    const Sums part = body(b, std::min(kChunk, n - b));
    if constexpr (std::is_same_v<Sums, double>) {
      total += part;
    } else {
      for (std::size_t k = 0; k < total.size(); ++k) total[k] += part[k];
    }
  }
  return total;
}

/// The correction pairs in a ring of `memory` slots, W = [s_0 .. s_{m-1} y_0 .. y_{m-1}] by slot, and
/// the dot products the two-loop recursion takes of them, kept as they are made: s_i'y_j for j
/// newer than (or as old as) i, y_i'y_j, and s_i'g, y_i'g for the gradient at the newest point.
class PairRing {
 public:
  PairRing(Eigen::Index n, int memory)
      : memory_(memory), w_(Eigen::MatrixXd::Zero(n, 2 * memory)), sy_(memory, memory), yy_(memory, memory),
        wg_(2 * memory), alpha_(memory), beta_(memory), v_(2 * memory) {}

  int count() const { return count_; }
  /// The slot of the k-th newest pair (k = 0: the newest).
  int slot(int k) const { return (newest_ - k + memory_) % memory_; }
  /// Where the next pair goes: the oldest pair's slot once the ring is full.
  int next_slot() const { return (newest_ + 1) % memory_; }
  auto s(int slot, Eigen::Index b, Eigen::Index len) { return w_.col(slot).segment(b, len); }
  auto y(int slot, Eigen::Index b, Eigen::Index len) { return w_.col(memory_ + slot).segment(b, len); }
  /// Rows [b, b + len) of W.
  auto rows(Eigen::Index b, Eigen::Index len) { return w_.middleRows(b, len); }

  /// The pair written at next_slot(), with s'y and y'y, becomes the newest; wg = W'g of the
  /// gradient at the new point (every slot, the new one included). Its products with the older
  /// pairs come from the gradients': s_i'y = s_i'g - s_i'g_old, y_i'y = y_i'g - y_i'g_old. That
  /// saves 2m dot products of n-vectors per iteration, which were as dear as the rest of the
  /// recursion; L-BFGS-B's compact form and VL-BFGS rest on such Gram products alike.
  void push(double sy, double yy, const Eigen::VectorXd& wg) {
    const int k = next_slot();
    for (int l = 0; l < count_; ++l) {
      const int i = slot(l);
      if (i == k) continue;  // the pair being replaced
      sy_(i, k) = wg[i] - wg_[i];
      yy_(i, k) = yy_(k, i) = wg[memory_ + i] - wg_[memory_ + i];
    }
    sy_(k, k) = sy;
    yy_(k, k) = yy;
    wg_ = wg;
    newest_ = k;
    count_ = std::min(count_ + 1, memory_);
  }

  /// The coefficients v of the direction q = -gamma g + W v = -H g, H the L-BFGS inverse Hessian
  /// with H0 = gamma I: the two-loop recursion on dot products alone.
  const Eigen::VectorXd& direction(double gamma) {
    const int m = count_;
    // Loop 1, newest to oldest: alpha_j = s_j'q / s_j'y_j, q = -g - sum over newer l of alpha_l y_l.
    for (int k = 0; k < m; ++k) {
      const int j = slot(k);
      double sq = -wg_[j];
      for (int l = 0; l < k; ++l) sq -= alpha_[slot(l)] * sy_(j, slot(l));
      alpha_[j] = sq / sy_(j, j);
    }
    // After loop 1, q = gamma (-g - sum of alpha_l y_l); loop 2, oldest to newest:
    // beta_j = y_j'r / s_j'y_j, r = q + sum over older l of (alpha_l - beta_l) s_l.
    for (int k = m - 1; k >= 0; --k) {
      const int j = slot(k);
      double yq = -wg_[memory_ + j];
      for (int l = 0; l < m; ++l) yq -= alpha_[slot(l)] * yy_(j, slot(l));
      double yr = gamma * yq;
      for (int l = k + 1; l < m; ++l) yr += (alpha_[slot(l)] - beta_[slot(l)]) * sy_(slot(l), j);
      beta_[j] = yr / sy_(j, j);
    }
    v_.setZero();
    for (int k = 0; k < m; ++k) {
      const int j = slot(k);
      v_[j] = alpha_[j] - beta_[j];
      v_[memory_ + j] = -gamma * alpha_[j];
    }
    return v_;
  }

 private:
  int memory_;
  Eigen::MatrixXd w_;
  Eigen::MatrixXd sy_, yy_;  ///< sy_(i, j) = s_i'y_j (j no older than i), yy_(i, j) = y_i'y_j, by slot
  Eigen::VectorXd wg_;       ///< W'g at the newest point
  std::vector<double> alpha_, beta_;
  Eigen::VectorXd v_;
  int newest_ = -1;
  int count_ = 0;
};

}  // namespace

LbfgsRunEnd run_fused(const FusedObjective& objective, int n, int memory) {
  Vector x, g, xt, gt, d;
  std::unique_ptr<PairRing> pairs;
  try {
    x.setZero(n);
    g.resize(n);
    xt.resize(n);
    gt.resize(n);
    d.resize(n);
    pairs = std::make_unique<PairRing>(n, memory);
  } catch (const std::bad_alloc&) {
    return {"out of memory", true};
  }
  Vector wg(2 * memory);
  const auto& evaluate = objective.evaluate;

  double f = evaluate(x, g);
  if (objective.stopped()) return {"stop"};
  // Steepest descent first, its unit step the first trial.
  d = -g;
  xt = x + d;
  double dg = g.dot(d);

  for (;;) {
    // LineSearchBacktracking with LBFGS_LINESEARCH_BACKTRACKING_WOLFE, from step 1, whose trial
    // point is already formed.
    if (dg > 0) return {"the moving direction increases the objective function value"};
    const double decrease = kSufficientDecrease * dg;
    double step = 1.0, ft = 0.0;
    double too_short = 0.0, too_long = std::numeric_limits<double>::infinity();  // the bracket
    const auto bracketed = [&] { return too_short > 0.0 && std::isfinite(too_long); };
    std::array<double, 3> sums{};  // g'd at the trial, s'y, y'y
    for (int trial = 0;; ++trial) {
      if (trial == kMaxTrials + kBisectionTrials || (trial == kMaxTrials && !bracketed()))
        return {"the line search routine reached the maximum number of iterations"};
      if (trial > 0) xt = x + step * d;
      ft = evaluate(xt, gt);
      if (objective.stopped()) return {"stop"};
      double width = kShrink;
      if (!(ft > f + step * decrease) && ft == ft) {
        // The pair this trial would give, written where it goes, with the curvature test's g'd,
        // s'y, y'y and the new gradient's products with every pair (W's rows in L1 by then).
        const int slot = pairs->next_slot();
        wg.setZero();
        sums = over_chunks(n, [&](Eigen::Index b, Eigen::Index len) {
          const auto gts = gt.segment(b, len);
          auto s = pairs->s(slot, b, len);
          auto y = pairs->y(slot, b, len);
          s = xt.segment(b, len) - x.segment(b, len);
          y = gts - g.segment(b, len);
          wg.noalias() += pairs->rows(b, len).transpose() * gts;
          return std::array<double, 3>{gts.dot(d.segment(b, len)), s.dot(y), y.squaredNorm()};
        });
        if (sums[0] >= kCurvature * dg) break;
        width = kGrow;
        too_short = std::max(too_short, step);
      } else {
        too_long = std::min(too_long, step);
      }
      if (step < kMinStep) return {"the line search step became smaller than the minimum value allowed"};
      if (step > kMaxStep) return {"the line search step became larger than the maximum value allowed"};
      if (trial + 1 < kMaxTrials || !bracketed())
        step *= width;
      else
        step = 0.5 * (too_short + too_long);
    }
    // The Wolfe conditions make s'y > 0 in exact arithmetic; at round-off it can fail, and the
    // recursion would then divide by zero. The run ends, to restart from its lowest point.
    const double sy = sums[1], yy = sums[2];
    if (!(sy > 0.0) || !std::isfinite(yy)) return {"a correction pair with s'y <= 0"};
    pairs->push(sy, yy, wg);
    x.swap(xt);
    g.swap(gt);
    f = ft;
    // The new direction, its first trial point x + d and g'd in one pass.
    const double gamma = sy / yy;
    const Vector& v = pairs->direction(gamma);
    dg = over_chunks(n, [&](Eigen::Index b, Eigen::Index len) {
      auto ds = d.segment(b, len);
      const auto gs = g.segment(b, len);
      ds.noalias() = pairs->rows(b, len) * v;
      ds -= gamma * gs;
      xt.segment(b, len) = x.segment(b, len) + ds;
      return gs.dot(ds);
    });
  }
}

LbfgsRunEnd run_fused(LbfgsRun& run, int n, int memory) {
  const FusedObjective objective{
      [&](const Vector& x, Vector& g) { return run.evaluate(static_cast<unsigned>(n), x.data(), g.data()); },
      [&] { return run.stop_requested; }};
  return run_fused(objective, n, memory);
}

}  // namespace oedo::detail
