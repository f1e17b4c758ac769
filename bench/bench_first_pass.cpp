// Benchmark of a pressure step's first pass (the new pressure, before any bond changes) under
// different solver (or model) settings, on identical starts: from each chosen snapshot of an `oedo run`
// output, the first pass of the next pressure, once per variant, the variants in turn. A whole run
// cannot tell two settings apart: each changes the path, and one heavy step on one path outweighs
// everything else (session 19: 48.7-165 s of later steps over seeds and settings). Here every
// variant starts from the same states.
//   bench_first_pass --from compaction.h5 --snapshots 1,2,3 --variant "" --variant solver.newton_patience=20
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <vector>

#include "oedo/io/output_file.hpp"
#include "oedo/run/equilibrate.hpp"
#include "oedo/scene/scene_io.hpp"
#include "oedo/solve/blas_library.hpp"
#include "oedo/solve/heap_tuning.hpp"
#include "snapshot_list.hpp"
#include "timing.hpp"

namespace {

using oedo::bench::median;

/// "key=value,key=value" (empty: the stored scene as it is) applied to the stored scene.
oedo::Scene with_variant(oedo::Scene scene, const std::string& variant) {
  std::size_t begin = 0;
  while (begin < variant.size()) {
    const std::size_t end = std::min(variant.find(',', begin), variant.size());
    oedo::apply_override(scene, variant.substr(begin, end - begin));
    begin = end + 1;
  }
  scene.solver.max_passes = 1;
  oedo::validate_scene(scene);
  return scene;
}


}  // namespace

int main(int argc, char** argv) {
  oedo::keep_freed_heap_memory();
  CLI::App app{"oedo first-pass benchmark: a pressure step's first pass from stored states, per variant of the solver or model keys"};
  std::string from, snapshots = "1,20,40";
  std::vector<std::string> variants;
  app.add_option("--from", from, "an oedo run output")->required();
  app.add_option("--snapshots", snapshots, "comma-separated snapshot indices (not the last one)")
      ->capture_default_str();
  app.add_option("--variant", variants,
                 "scene overrides \"key=value,key=value\" on top of the stored scene (\"\" = as stored); repeat "
                 "for each variant, the first is the reference of the ratios")
      ->required();
  CLI11_PARSE(app, argc, argv);
  try {
    const oedo::Scene stored = oedo::parse_scene(oedo::read_header(from).scene_toml, from + ":/scene");
    // A variant may change the model (core, bonds) as well as the solver, hence a model each.
    std::vector<oedo::Scene> scenes;
    std::vector<oedo::Model> models;
    for (const std::string& v : variants) {
      scenes.push_back(with_variant(stored, v));
      models.push_back(oedo::Model::from_scene(scenes.back()));
    }
    const int n = static_cast<int>(variants.size());
    std::printf("# blas: %s\n", oedo::blas_description().c_str());
    for (int v = 0; v < n; ++v) std::printf("# variant %d: %s\n", v, variants[v].empty() ? "(stored scene)" : variants[v].c_str());
    std::printf("%-9s %10s", "snapshot", "P/P_o");
    for (int v = 0; v < n; ++v) std::printf(" %7s%-2d %8s%-2d", "iter", v, "cpu[s]", v);
    std::printf("  %s\n", "outcome of the last variant");
    std::vector<double> total(n, 0.0);
    std::vector<std::vector<double>> ratio(n);
    std::vector<int> unconverged(n, 0);
    for (const int k : oedo::bench::parse_snapshot_list(snapshots, oedo::snapshot_count(from) - 1)) {
      const oedo::State start = oedo::read_snapshot(from, k);
      const double p = oedo::read_snapshot_attributes(from, k + 1).at("pressure");
      std::printf("%-9d %10.4g", k, p);
      std::string outcome;
      double reference = 0.0;
      for (int v = 0; v < n; ++v) {
        oedo::State state = start;
        oedo::MinimizeSummary first;
        oedo::equilibrate(state, models[v], p, scenes[v].solver, {},
                          [&](const oedo::PassReport& pass) { first = pass.minimization; });
        total[v] += first.seconds;
        if (v == 0) reference = first.seconds;
        ratio[v].push_back(first.seconds / reference);
        if (first.termination != oedo::Termination::converged) ++unconverged[v];
        std::printf(" %9d %10.3f", first.iterations, first.seconds);
        outcome = first.message.substr(0, first.message.find(';'));
        if (const auto lbfgs = first.message.find("(after L-BFGS"); lbfgs != std::string::npos)
          outcome += " " + first.message.substr(lbfgs);
      }
      std::printf("  %s\n", outcome.c_str());
      std::fflush(stdout);
    }
    std::printf("# CPU of the first passes, in all (median ratio per start to variant 0; passes not converged):\n");
    for (int v = 0; v < n; ++v)
      std::printf("#   variant %d: %.2f s (x%.3f; median per start x%.3f; %d not converged)\n", v, total[v],
                  total[v] / total[0], median(ratio[v]), unconverged[v]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_first_pass: %s\n", e.what());
    return 1;
  }
  return 0;
}
