// Benchmark of the README's main job: for each solver, the whole pressure protocol of a scene,
// repeated; prints the median time per pressure step and in total, and the worst relative residual
// reached, the first step apart (the fresh sediment's collapse), and the peak memory of the process.
// Solvers run one after the other in the same process so that ratios are side by side.
//   bench_compaction [SCENE] [--set k=v ...] [--solvers newton,lbfgs,explicit] [--repeat 3]
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <sstream>

#include <sys/resource.h>

#include "oedo/build/initial_state.hpp"
#include "oedo/run/equilibrate.hpp"
#include "oedo/run/pressure_protocol.hpp"
#include "oedo/scene/scene_io.hpp"
#include "oedo/solve/blas_library.hpp"
#include "oedo/solve/heap_tuning.hpp"
#include "timing.hpp"

namespace {

using oedo::bench::median;


struct Outcome {
  double cpu = 0.0, wall = 0.0, worst_residual = 0.0, final_phi = 0.0;
  double first_step_cpu = 0.0;  ///< the fresh sediment's first equilibrium, usually the costliest
  std::vector<double> later_step_cpu;
  int steps = 0, unsettled = 0;
};

/// Peak resident memory of this process so far [MB].
double peak_memory_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;  // kilobytes on Linux
}

Outcome compact(const oedo::Scene& scene) {
  const oedo::Model model = oedo::Model::from_scene(scene);
  oedo::State state = oedo::build_initial_state(scene, model);
  Outcome o;
  const auto wall0 = std::chrono::steady_clock::now();
  const double cpu0 = double(std::clock()) / CLOCKS_PER_SEC;
  for (double p : oedo::pressure_steps(scene.pressure)) {
    const oedo::StepReport r = oedo::equilibrate(state, model, p, scene.solver);
    if (o.steps == 0)
      o.first_step_cpu = r.cpu_seconds;
    else
      o.later_step_cpu.push_back(r.cpu_seconds);
    o.worst_residual = std::max(o.worst_residual, r.last.residual.relative);
    o.unsettled += !r.settled;
    o.final_phi = r.observed.phi;
    ++o.steps;
  }
  o.cpu = double(std::clock()) / CLOCKS_PER_SEC - cpu0;
  o.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  oedo::keep_freed_heap_memory();
  CLI::App app{"oedo compaction benchmark: time per pressure step and in total, per solver"};
  std::string file, solvers = "newton,lbfgs";
  std::vector<std::string> overrides;
  int repeat = 3;
  app.add_option("SCENE", file, "scene file; none = the default scene");
  app.add_option("--set", overrides, "scene override KEY=VALUE");
  app.add_option("--solvers", solvers, "comma-separated: newton, lbfgs, explicit")->capture_default_str();
  app.add_option("--repeat", repeat, "runs per solver (median reported)")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    std::printf("# blas: %s\n", oedo::blas_description().c_str());
    std::printf("%-9s %6s %12s %14s %12s %12s %13s %12s %10s %9s %9s\n", "solver", "steps", "cpu/step[s]",
                "first step[s]", "later[s]", "cpu total[s]", "wall total[s]", "worst resid", "unsettled", "phi_end",
                "peak[MB]");
    std::stringstream list(solvers);
    for (std::string name; std::getline(list, name, ',');) {
      std::vector<std::string> all = overrides;
      all.push_back("solver.kind=" + name);
      const oedo::Scene scene =
          oedo::load_scene(file.empty() ? std::nullopt : std::optional<std::filesystem::path>(file), all);
      std::vector<double> cpu, wall, first, later;
      Outcome last;
      for (int r = 0; r < repeat; ++r) {
        last = compact(scene);
        cpu.push_back(last.cpu);
        wall.push_back(last.wall);
        first.push_back(last.first_step_cpu);
        if (!last.later_step_cpu.empty()) later.push_back(median(last.later_step_cpu));
      }
      // later[s]: the median over repeats of each run's median step after the first.
      std::printf("%-9s %6d %12.4f %14.3f %12.4f %12.3f %13.3f %12.3e %10d %9.5f %9.1f\n", name.c_str(),
                  last.steps, median(cpu) / last.steps, median(first), later.empty() ? 0.0 : median(later),
                  median(cpu), median(wall), last.worst_residual, last.unsettled, last.final_phi, peak_memory_mb());
      std::fflush(stdout);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_compaction: %s\n", e.what());
    return 1;
  }
  return 0;
}
