// The two libraries that can drive an L-BFGS run (lbfgs_run.hpp; oedo's own driver is
// lbfgs_fused.cpp). Both minimize the same
// LbfgsRun::evaluate from u = 0 and end when it requests a stop; neither gets a tolerance of its
// own, so that the stop that counts is ours.
#include <LBFGS.h>
#include <nlopt.h>

#include <cmath>
#include <exception>
#include <memory>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

#include "lbfgs_run.hpp"

namespace oedo::detail {
namespace {

std::string nlopt_code(nlopt_result r) {
  const char* name = nlopt_result_to_string(r);
  std::string s = name ? name : "unknown";
  return s.rfind("NLOPT_", 0) == 0 ? s : "NLOPT_" + s;
}

struct NloptRun {
  LbfgsRun& run;
  nlopt_opt opt;
};

double nlopt_objective(unsigned n, const double* x, double* grad, void* data) {
  NloptRun& r = *static_cast<NloptRun*>(data);
  const double value = r.run.evaluate(n, x, grad);
  if (r.run.stop_requested) nlopt_force_stop(r.opt);
  return value;
}

struct OptDeleter {
  void operator()(nlopt_opt o) const { nlopt_destroy(o); }
};

/// Thrown out of LBFGSpp's objective to end the run (it has no stop request of its own).
struct StopRequested {};

}  // namespace

LbfgsRunEnd run_with_nlopt(LbfgsRun& run, int n, int memory) {
  std::unique_ptr<nlopt_opt_s, OptDeleter> opt(nlopt_create(NLOPT_LD_LBFGS, static_cast<unsigned>(n)));
  if (!opt) return {"nlopt_create failed", true};
  NloptRun data{run, opt.get()};
  nlopt_set_min_objective(opt.get(), nlopt_objective, &data);
  nlopt_set_vector_storage(opt.get(), static_cast<unsigned>(memory));
  nlopt_set_maxeval(opt.get(), run.max_evaluations);
  // No NLopt tolerance: its only remaining own stops are line-search failure and its absolute
  // gradient test, which the LbfgsObjective's scaling puts below our tolerance.
  nlopt_set_ftol_rel(opt.get(), 0.0);
  nlopt_set_ftol_abs(opt.get(), 0.0);
  nlopt_set_xtol_rel(opt.get(), 0.0);
  std::vector<double> x(static_cast<std::size_t>(n), 0.0);
  double minf = 0.0;
  const nlopt_result code = nlopt_optimize(opt.get(), x.data(), &minf);
  return {nlopt_code(code), code == NLOPT_INVALID_ARGS || code == NLOPT_OUT_OF_MEMORY};
}

LbfgsRunEnd run_with_lbfgspp(LbfgsRun& run, int n, int memory) {
  LBFGSpp::LBFGSParam<double> param;
  param.m = memory;
  param.epsilon = 0.0;  // no gradient test of its own
  param.epsilon_rel = 0.0;
  param.max_iterations = 0;  // the evaluation budget is ours
  // Of LBFGSpp's line searches on the peer problem (bench/peer, N = 4000, phi = 0.645, ten starts,
  // 5 pairs, a prototype build): backtracking to the Wolfe conditions took a median 6.90 s, to the
  // strong Wolfe conditions 7.26 s; Nocedal and Wright's zoom, tried on seed 6, spent the whole
  // budget (200000 evaluations) below a relative residual of 2e-8.
  param.linesearch = LBFGSpp::LBFGS_LINESEARCH_BACKTRACKING_WOLFE;
  // LBFGSpp's first trial moves its variables a unit length along -g; ours is meant to be the unit
  // steepest-descent step in u (LbfgsObjective). In w = u / |g(0)| the two agree, and L-BFGS's
  // later steps are invariant under a uniform scale (a power of two scales it exactly). Without,
  // every run on the peer problem (N = 4000, phi = 0.645) ended in a failed line search: 31 runs,
  // 683 evaluations, the relative residual still 1.5.
  Eigen::VectorXd g0(n), u(n);
  const double f0 = run.evaluate(static_cast<unsigned>(n), Eigen::VectorXd::Zero(n).eval().data(), g0.data());
  if (run.stop_requested) return {"stop"};
  const double norm = g0.norm();
  const double alpha = norm > 0.0 && std::isfinite(norm) ? norm : 1.0;
  bool first = true;
  auto objective = [&](const Eigen::VectorXd& w, Eigen::VectorXd& g) {
    if (first) {  // LBFGSpp's own evaluation of the start
      first = false;
      g = alpha * g0;
      return f0;
    }
    u = alpha * w;
    const double value = run.evaluate(static_cast<unsigned>(n), u.data(), g.data());  // g has n entries
    if (run.stop_requested) throw StopRequested{};
    g *= alpha;  // in place: the same products as through a buffer of our own
    return value;
  };
  LBFGSpp::LBFGSSolver<double, LBFGSpp::LineSearchBacktracking> solver(param);
  Eigen::VectorXd w = Eigen::VectorXd::Zero(n);
  double fw = 0.0;
  try {
    solver.minimize(objective, w, fw);
    return {"LBFGSpp returned"};
  } catch (const StopRequested&) {
    return {"stop"};
  } catch (const std::bad_alloc&) {
    return {"LBFGSpp: out of memory", true};
  } catch (const std::invalid_argument& e) {
    return {std::string("LBFGSpp: ") + e.what(), true};
  } catch (const std::exception& e) {  // its line search failed: restart from the base
    return {std::string("LBFGSpp: ") + e.what()};
  }
}

}  // namespace oedo::detail
