// Benchmark of the README's main job: for each solver, the whole pressure protocol of a scene,
// repeated; prints the median time per pressure step and in total, and the worst relative residual
// reached. Solvers run one after the other in the same process so that ratios are side by side.
//   bench_compaction [SCENE] [--set k=v ...] [--solvers newton,lbfgs,explicit] [--repeat 3]
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <sstream>

#include "oedo/build/initial_state.hpp"
#include "oedo/run/equilibrate.hpp"
#include "oedo/run/pressure_protocol.hpp"
#include "oedo/scene/scene_io.hpp"

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Outcome {
  double cpu = 0.0, wall = 0.0, worst_residual = 0.0, final_phi = 0.0;
  int steps = 0, unsettled = 0;
};

Outcome compact(const oedo::Scene& scene) {
  const oedo::Model model = oedo::Model::from_scene(scene);
  oedo::State state = oedo::build_initial_state(scene, model);
  Outcome o;
  const auto wall0 = std::chrono::steady_clock::now();
  const double cpu0 = double(std::clock()) / CLOCKS_PER_SEC;
  for (double p : oedo::pressure_steps(scene.pressure)) {
    const oedo::StepReport r = oedo::equilibrate(state, model, p, scene.solver);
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
    std::printf("%-9s %6s %12s %12s %12s %12s %10s %9s\n", "solver", "steps", "cpu/step[s]", "cpu total[s]",
                "wall total[s]", "worst resid", "unsettled", "phi_end");
    std::stringstream list(solvers);
    for (std::string name; std::getline(list, name, ',');) {
      std::vector<std::string> all = overrides;
      all.push_back("solver.kind=" + name);
      const oedo::Scene scene =
          oedo::load_scene(file.empty() ? std::nullopt : std::optional<std::filesystem::path>(file), all);
      std::vector<double> cpu, wall;
      Outcome last;
      for (int r = 0; r < repeat; ++r) {
        last = compact(scene);
        cpu.push_back(last.cpu);
        wall.push_back(last.wall);
      }
      std::printf("%-9s %6d %12.4f %12.3f %12.3f %12.3e %10d %9.5f\n", name.c_str(), last.steps,
                  median(cpu) / last.steps, median(cpu), median(wall), last.worst_residual, last.unsettled,
                  last.final_phi);
      std::fflush(stdout);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_compaction: %s\n", e.what());
    return 1;
  }
  return 0;
}
