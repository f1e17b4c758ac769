// What an iterative linear solver would cost Newton, against CHOLMOD, on real systems. From each
// chosen snapshot of an `oedo run` output: the Hessian there, the gradient at the run's next
// pressure (a first pass's first right-hand side) and the system (H + mu D) p = -g for several
// shifts mu, D_ii = max(|H_ii|, 0.1 median |H|). Solved by CHOLMOD (numeric factorization plus
// solve; the symbolic analysis, which Newton reuses over many factorizations, apart) and by
// conjugate gradients with a Jacobi and an incomplete-Cholesky preconditioner to relative residuals
// 1e-2 and 1e-6 (an inexact Newton step needs the first, a converging one more).
//
// This is Newton's system up to what newton.cpp adds: the pinned global translations (here the
// shift regularizes them), the per-dof length in D's floor and the barrier duals. Those change the
// spectrum at the margins; the question here is the order of magnitude, factorization against
// Krylov iterations, and how each grows with N.
//   bench_krylov --from compaction.h5 --snapshots 1,20,45 --shifts 1e-2,1e-4,1e-6
#include <CLI/CLI.hpp>
#include <Eigen/CholmodSupport>
#include <Eigen/IterativeLinearSolvers>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "oedo/energy/enthalpy.hpp"
#include "oedo/io/output_file.hpp"
#include "oedo/scene/scene_io.hpp"
#include "oedo/solve/blas_library.hpp"
#include "oedo/solve/heap_tuning.hpp"
#include "snapshot_list.hpp"
#include "solve/cholmod_wrap.hpp"
#include "timing.hpp"

namespace {

using oedo::bench::median;
using oedo::bench::time_median;
using Matrix = Eigen::SparseMatrix<double>;

/// D of the bench's system: |H_ii|, floored at a tenth of the median (a dof nothing resists yet).
Eigen::VectorXd marquardt_like_diagonal(const Matrix& upper) {
  Eigen::VectorXd d = upper.diagonal().cwiseAbs();
  std::vector<double> v(d.data(), d.data() + d.size());
  const double floor = 0.1 * median(v);
  return d.cwiseMax(floor);
}

/// A preconditioner that holds the stiff couplings exactly: the Cholesky factor of H with every
/// off-diagonal entry weaker than drop_threshold * sqrt(H_ii H_jj) removed and its magnitude added to
/// both diagonals. Then M - H is a sum of positive semidefinite 2x2 blocks, M >= H > 0, and the
/// preconditioned spectrum lies in (0, 1]: a pair held by the barrier, thousands of times stiffer
/// than its neighbours, is solved by the factor, the weak rest by the iterations. The factor is of
/// a sparser matrix than H, so cheaper than Newton's own when few couplings are stiff.
class DroppedCholesky {
 public:
  // Eigen's ConjugateGradient builds its preconditioner itself, so the threshold goes in, and what
  // the factor kept comes out, through statics (one solve at a time).
  static inline double drop_threshold = 0.1;
  static inline double kept_fraction = 0.0, factor_nonzeros = 0.0;

  DroppedCholesky() = default;
  template <class M>
  explicit DroppedCholesky(const M& full) { compute(full); }
  template <class M>
  DroppedCholesky& analyzePattern(const M&) { return *this; }
  template <class M>
  DroppedCholesky& factorize(const M& full) { return compute(full); }
  template <class M>
  DroppedCholesky& compute(const M& full) {
    Eigen::VectorXd diag = Eigen::VectorXd::Zero(full.rows());
    for (int j = 0; j < full.outerSize(); ++j)
      for (typename M::InnerIterator it(full, j); it; ++it)
        if (it.row() == j) diag[j] = it.value();
    Eigen::VectorXd added = Eigen::VectorXd::Zero(full.rows());
    std::vector<Eigen::Triplet<double>> kept;
    long off = 0, keep = 0;
    for (int j = 0; j < full.outerSize(); ++j)
      for (typename M::InnerIterator it(full, j); it; ++it) {
        const int i = static_cast<int>(it.row());
        if (i >= j) continue;  // the upper triangle's off-diagonal entries; the diagonal below
        ++off;
        if (std::abs(it.value()) >= drop_threshold * std::sqrt(diag[i] * diag[j])) {
          kept.emplace_back(i, j, it.value());
          ++keep;
        } else {
          added[i] += std::abs(it.value());
          added[j] += std::abs(it.value());
        }
      }
    for (int k = 0; k < full.rows(); ++k) kept.emplace_back(k, k, diag[k] + added[k]);
    Matrix upper(full.rows(), full.cols());
    upper.setFromTriplets(kept.begin(), kept.end());
    llt_.compute(upper);
    kept_fraction = off > 0 ? static_cast<double>(keep) / static_cast<double>(off) : 1.0;
    factor_nonzeros = static_cast<double>(llt_.cholmod().lnz);
    return *this;
  }
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const { return llt_.solve(b); }
  Eigen::ComputationInfo info() const { return llt_.info(); }

 private:
  Eigen::CholmodDecomposition<Matrix, Eigen::Upper> llt_;
};

struct KrylovResult {
  int iterations = 0;
  double seconds = 0.0, residual = 0.0;
};

template <class Preconditioner>
KrylovResult solve_cg(const Matrix& full, const Eigen::VectorXd& rhs, double tolerance, int repeat) {
  Eigen::ConjugateGradient<Matrix, Eigen::Lower | Eigen::Upper, Preconditioner> cg;
  cg.setTolerance(tolerance);
  cg.setMaxIterations(20000);
  KrylovResult out;
  Eigen::VectorXd x;
  out.seconds = time_median(repeat, [&] {
    cg.compute(full);
    x = cg.solve(rhs);
  });
  out.iterations = static_cast<int>(cg.iterations());
  out.residual = (full * x - rhs).norm() / rhs.norm();
  return out;
}

void print_krylov(const char* name, double tolerance, const KrylovResult& r, double direct) {
  std::printf("  %-8s to %-6.0e %6d it %9.2f ms %8.2fx direct  (residual %.1e%s)\n", name, tolerance, r.iterations,
              1e3 * r.seconds, r.seconds / direct, r.residual, r.iterations >= 20000 ? ", cap" : "");
}

void measure(int snapshot, const oedo::State& state, const oedo::Model& model, double p_next,
             const std::vector<double>& shifts, const std::vector<double>& drop_thresholds, int repeat) {
  const oedo::DofMap dofs = oedo::DofMap::build(state, model);
  const oedo::Enthalpy enthalpy(model, p_next * model.P_o, 1);
  const oedo::Evaluation ev = enthalpy.evaluate(state, dofs, oedo::Need::hessian);
  const Matrix upper = oedo::detail::upper_from_triplets(ev.triplets, dofs.size);
  const Eigen::VectorXd rhs = -ev.gradient;
  const Eigen::VectorXd d = marquardt_like_diagonal(upper);

  oedo::detail::CholmodCommon common(true);
  oedo::detail::UpperBlockMatrix matrix(common.get());
  matrix.update_pattern(upper, dofs.groups());
  const std::vector<char> none(dofs.size, 0);
  matrix.fill(upper, Eigen::VectorXd(), none, d);
  oedo::detail::CholmodFactor factor(common.get());
  factor.analyze(matrix.get());
  const double analyse = time_median(repeat, [&] {
    oedo::detail::CholmodFactor f(common.get());
    f.analyze(matrix.get());
  });
  Matrix full = upper.selfadjointView<Eigen::Upper>();
  Eigen::VectorXd x = rhs;
  const double matvec = time_median(repeat, [&] { x.noalias() = full * rhs; });
  // shifted_cg's product, from the upper triangle Newton assembles.
  const double upper_matvec =
      time_median(repeat, [&] { x.noalias() = upper.selfadjointView<Eigen::Upper>() * rhs; });
  std::printf("snapshot %d: N %zu, %d dofs, P/P_o next %.4g, nnz(H) %ld (full), H x %.3f ms (from the upper "
              "triangle %.3f ms), analysis %.2f ms, nnz(L) %.0f, factorization %.3g flop\n",
              snapshot, state.position.size(), dofs.size, p_next, static_cast<long>(full.nonZeros()), 1e3 * matvec,
              1e3 * upper_matvec, 1e3 * analyse, static_cast<double>(common.get()->lnz), common.get()->fl);
  for (const double mu : shifts) {
    matrix.fill(upper, Eigen::VectorXd(), none, mu * d);
    oedo::detail::FactorStatus status{};
    const double direct = time_median(repeat, [&] {
      status = factor.factorize(matrix.get());
      if (status == oedo::detail::FactorStatus::ok) x = factor.solve(rhs);
    });
    Matrix shifted = full;
    for (int k = 0; k < dofs.size; ++k) shifted.coeffRef(k, k) += mu * d[k];
    const bool positive = status == oedo::detail::FactorStatus::ok;
    std::printf(" mu %.0e: CHOLMOD factorize + solve %.2f ms%s\n", mu, 1e3 * direct,
                positive ? "" : " (not positive definite: CG's answer below is meaningless)");
    for (const double tol : {1e-2, 1e-6}) {
      print_krylov("jacobi", tol, solve_cg<Eigen::DiagonalPreconditioner<double>>(shifted, rhs, tol, repeat), direct);
      print_krylov("ichol", tol,
                   solve_cg<Eigen::IncompleteCholesky<double, Eigen::Lower | Eigen::Upper>>(shifted, rhs, tol, repeat),
                   direct);
      for (const double theta : drop_thresholds) {
        DroppedCholesky::drop_threshold = theta;
        const KrylovResult r = solve_cg<DroppedCholesky>(shifted, rhs, tol, repeat);
        char name[32];
        std::snprintf(name, sizeof name, "drop%.0e", theta);
        print_krylov(name, tol, r, direct);
        std::printf("             kept %.3f of the off-diagonal entries, nnz(L) %.0f\n", DroppedCholesky::kept_fraction,
                    DroppedCholesky::factor_nonzeros);
      }
    }
    std::fflush(stdout);
  }
}

}  // namespace

int main(int argc, char** argv) {
  oedo::keep_freed_heap_memory();
  CLI::App app{"oedo Krylov benchmark: conjugate gradients against CHOLMOD on Newton's systems"};
  std::string from, snapshots = "1,20,-2";
  std::vector<double> shifts{1e-2, 1e-4, 1e-6};
  std::vector<double> drop_thresholds;
  int repeat = 3;
  app.add_option("--from", from, "an oedo run output")->required();
  app.add_option("--snapshots", snapshots, "comma-separated snapshot indices (not the last one)")
      ->capture_default_str();
  app.add_option("--shifts", shifts, "comma-separated shifts mu of H + mu D")->delimiter(',')->capture_default_str();
  app.add_option("--drop", drop_thresholds,
                 "comma-separated thresholds of a Cholesky preconditioner without the weak couplings (none: not run)")
      ->delimiter(',');
  app.add_option("--repeat", repeat, "runs per solve (median reported)")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    std::printf("# blas: %s\n", oedo::blas_description().c_str());
    const oedo::Scene scene = oedo::parse_scene(oedo::read_header(from).scene_toml, from + ":/scene");
    const oedo::Model model = oedo::Model::from_scene(scene);
    for (const int k : oedo::bench::parse_snapshot_list(snapshots, oedo::snapshot_count(from) - 1)) {
      const double p_next = oedo::read_snapshot_attributes(from, k + 1).at("pressure");
      measure(k, oedo::read_snapshot(from, k), model, p_next, shifts, drop_thresholds, repeat);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_krylov: %s\n", e.what());
    return 1;
  }
  return 0;
}
