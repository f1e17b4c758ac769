// Benchmark of the Newton solver itself on real configurations: from each chosen snapshot of an
// `oedo run` output, one minimization (one bond pass) at the run's next pressure, as a compaction
// step starts (or, with --own-pressure, at the snapshot's own pressure: a stalled step's stored
// state then shows the stall again). Prints the solver's counters (iterations, factorizations and
// how many were not positive definite, symbolic analyses, evaluations, undamped retries) and the
// CPU time, so that a change to the solver can be compared on identical starts, side by side with
// the binary before it.
//   bench_newton --from compaction.h5 --snapshots 0,12,20,30,38,44
#include <CLI/CLI.hpp>
#include <cstdio>
#include <ctime>

#include "oedo/energy/enthalpy.hpp"
#include "oedo/io/output_file.hpp"
#include "oedo/scene/scene_io.hpp"
#include "oedo/solve/newton.hpp"
#include "oedo/solve/blas_library.hpp"
#include "oedo/solve/heap_tuning.hpp"
#include "solve/block_cache.hpp"
#include "solve/serial_regions.hpp"
#include "snapshot_list.hpp"

namespace {

double seconds(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

int main(int argc, char** argv) {
  oedo::keep_freed_heap_memory();
  CLI::App app{"oedo Newton benchmark: one minimization per snapshot, at the run's next pressure"};
  std::string from, snapshots = "0,20,40";
  app.add_option("--from", from, "an oedo run output")->required();
  app.add_option("--snapshots", snapshots, "comma-separated snapshot indices (not the last one)")
      ->capture_default_str();
  bool zero_modes = false;
  app.add_flag("--zero-modes", zero_modes,
               "count the final Hessian's near-zero modes, as a lone minimize_newton does (a compaction step's "
               "passes do not; it counts once per step)");
  oedo::NewtonOptions defaults;
  double max_step = defaults.max_step;
  app.add_option("--max-step", max_step, "NewtonOptions::max_step, the trust radius's cap")->capture_default_str();
  double pattern_margin = defaults.pattern_margin;
  app.add_option("--pattern-margin", pattern_margin, "NewtonOptions::pattern_margin")->capture_default_str();
  bool barrier_duals = defaults.barrier_duals;
  app.add_option("--barrier-duals", barrier_duals, "NewtonOptions::barrier_duals")->capture_default_str();
  double initial_shift = defaults.initial_shift;
  app.add_option("--initial-shift", initial_shift, "NewtonOptions::initial_shift")->capture_default_str();
  bool undamped_retry = defaults.undamped_retry;
  app.add_option("--undamped-retry", undamped_retry, "NewtonOptions::undamped_retry")->capture_default_str();
  std::string linear = "cholmod";
  app.add_option("--linear", linear, "NewtonOptions::linear: cholmod | cg | auto (solver.newton_linear)")
      ->check(CLI::IsMember({"cholmod", "cg", "auto"}))
      ->capture_default_str();
  int threads = 0;
  app.add_option("--threads", threads,
                 "threads of the bond and core terms (solver.threads; 0 = the stored scene's, which a resumed run "
                 "would keep)")
      ->check(CLI::Range(0, 256));
  bool inline_regions = true;
  app.add_option("--inline-regions", inline_regions,
                 "OpenMP regions of one thread (CHOLMOD's) run as plain calls (1) or by libgomp (0) (serial_regions.hpp)")
      ->capture_default_str();
  bool speculative_shifts = defaults.speculative_shifts;
  app.add_option("--speculative-shifts", speculative_shifts,
                 "NewtonOptions::speculative_shifts (with --threads 2 or more: the next shift factorized beside each "
                 "one tried)")
      ->capture_default_str();
  int factorization_threads = -1;
  app.add_option("--factorization-threads", factorization_threads,
                 "NewtonOptions::factorization_threads (0: CHOLMOD's numeric factorization; n: oedo's own on n "
                 "threads; -1: as a run sets it, the energy terms' threads from two on, else 0)")
      ->check(CLI::Range(-1, 256))
      ->capture_default_str();
  bool own_pressure = false;
  app.add_flag("--own-pressure", own_pressure,
               "minimize each snapshot at its own pressure instead of the next one (a stalled step's stored state "
               "repeats its stall); the last snapshot is then allowed");
  CLI11_PARSE(app, argc, argv);
  oedo::detail::set_serial_regions_inline(inline_regions);
  try {
    const oedo::Scene scene = oedo::parse_scene(oedo::read_header(from).scene_toml, from + ":/scene");
    const oedo::Model model = oedo::Model::from_scene(scene);
    const int count = oedo::snapshot_count(from);
    std::printf("# blas: %s\n", oedo::blas_description().c_str());
    std::printf("%-9s %10s %6s %6s %7s %7s %6s %6s %7s %7s %9s %9s  %s\n", "snapshot", "P/P_o", "dofs", "iter",
                "factor", "not_pd", "anal", "evals", "infeas", "undamp", "cpu[s]", "wall[s]", "outcome");
    if (linear != "cholmod")
      std::printf("# --linear %s: the factor column counts CG solves too, the line after each row their iterations\n",
                  linear.c_str());
    // Each start needs the next snapshot's pressure, so the last snapshot cannot start, unless it
    // keeps its own.
    const int next = own_pressure ? 0 : 1;
    for (const int k : oedo::bench::parse_snapshot_list(snapshots, count - next)) {
      oedo::State state = oedo::read_snapshot(from, k);
      const double p = oedo::read_snapshot_attributes(from, k + next).at("pressure");
      const oedo::DofMap dofs = oedo::DofMap::build(state, model);
      const oedo::Enthalpy enthalpy(model, p * model.P_o, threads > 0 ? threads : scene.solver.threads);
      oedo::NewtonOptions options;
      options.tolerance = scene.solver.tolerance;
      options.max_iterations = scene.solver.max_iterations;
      options.count_zero_modes = zero_modes;
      options.max_step = max_step;
      options.pattern_margin = pattern_margin;
      options.barrier_duals = barrier_duals;
      options.undamped_retry = undamped_retry;
      options.speculative_shifts = speculative_shifts;
      options.factorization_threads =
          factorization_threads >= 0 ? factorization_threads
                                     : oedo::NewtonOptions::factorization_threads_for(enthalpy.threads());
      options.initial_shift = initial_shift;
      options.linear = linear == "cg"     ? oedo::NewtonLinear::cg
                       : linear == "auto" ? oedo::NewtonLinear::automatic
                                          : oedo::NewtonLinear::cholmod;
      oedo::NewtonStatistics stats;
      const double t0 = seconds(CLOCK_PROCESS_CPUTIME_ID), w0 = seconds(CLOCK_MONOTONIC);
      const oedo::MinimizeSummary s = oedo::minimize_newton(state, dofs, enthalpy, options, &stats);
      const double cpu = seconds(CLOCK_PROCESS_CPUTIME_ID) - t0, wall = seconds(CLOCK_MONOTONIC) - w0;
      std::printf("%-9d %10.4g %6d %6d %7d %7d %6d %6d %7d %7d %9.3f %9.3f  %s\n", k, p, dofs.size, s.iterations,
                  stats.factorizations + stats.cg_solves, stats.not_positive_definite, stats.analyses, s.evaluations,
                  stats.infeasible_trials, stats.undamped_retries, cpu, wall,
                  s.message.substr(0, s.message.find(';')).c_str());
      if (stats.spare_factorizations > 0)
        std::printf("#   %d factorizations of the next shift on the second thread\n", stats.spare_factorizations);
      if (stats.cg_solves > 0)
        std::printf("#   cg: %d solves, %ld iterations (%.0f per solve)%s\n", stats.cg_solves, stats.cg_iterations,
                    static_cast<double>(stats.cg_iterations) / stats.cg_solves,
                    stats.cg_fallbacks ? ", then factorizations" : "");
      std::fflush(stdout);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_newton: %s\n", e.what());
    return 1;
  }
  const oedo::detail::BlockCacheStatistics cache = oedo::detail::cholmod_block_cache_statistics();
  std::printf("# CHOLMOD blocks of 32 MiB and more: %ld from the cache, %ld mapped afresh\n", cache.hits,
              cache.misses);
  return 0;
}
