// How much of a stored state's residual force is rounding: the gradient at the state against the
// gradient of the same state shifted rigidly, spheres and walls together (measured_gradient_noise,
// the measurement Newton makes at a stall), which a laterally periodic scene leaves exactly
// invariant, so any difference is rounding alone. Per snapshot it prints the measured noise against
// Newton's round-off floor estimate at factor 1 (src/solve/roundoff_floor.hpp; Newton uses 32 times
// it), its worst ratio per kind of dof, and the dofs whose residual exceeds that floor, with their
// residual over the measured noise: about 1 or below means the residual is rounding, well above 1
// that it is not.
//   bench_gradient_noise --from run.h5 --snapshots 1,20,-1
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "oedo/energy/enthalpy.hpp"
#include "oedo/io/output_file.hpp"
#include "oedo/scene/scene_io.hpp"
#include "oedo/solve/heap_tuning.hpp"
#include "oedo/solve/newton.hpp"
#include "oedo/solve/residual.hpp"
#include "solve/roundoff_floor.hpp"
#include "snapshot_list.hpp"

namespace {

// The kinds of dof, each with its own kind of floor estimate (roundoff_floor.hpp): the worst ratio
// of measured noise to the estimate per kind says where the estimate is short.
enum DofKind { lateral, vertical, rotation, wall, kinds };
const char* const kind_name[kinds] = {"x,y", "z", "rot", "wall"};

std::vector<int> dof_kinds(const oedo::DofMap& dofs) {
  std::vector<int> kind(dofs.size, -1);
  for (std::size_t i = 0; i < dofs.translation.size(); ++i) {
    kind[dofs.translation[i]] = kind[dofs.translation[i] + 1] = lateral;
    kind[dofs.translation[i] + 2] = vertical;
    if (dofs.rotation[i] >= 0)
      for (int k = 0; k < 3; ++k) kind[dofs.rotation[i] + k] = rotation;
  }
  if (dofs.wall_bottom >= 0) kind[dofs.wall_bottom] = wall;
  if (dofs.wall_top >= 0) kind[dofs.wall_top] = wall;
  return kind;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace

int main(int argc, char** argv) {
  oedo::keep_freed_heap_memory();
  CLI::App app{"oedo gradient noise: measured rounding of the residual force against Newton's floor estimate"};
  std::string from, snapshots = "1,-1";
  int shifts = 6, listed = 20;
  app.add_option("--from", from, "an oedo run output (a laterally periodic scene)")->required();
  app.add_option("--snapshots", snapshots, "comma-separated snapshot indices, -1 = last")->capture_default_str();
  app.add_option("--shifts", shifts, "rigid shifts measured (the noise is their largest difference)")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  app.add_option("--list", listed, "dofs over Newton's floor listed per snapshot, the worst first")
      ->check(CLI::Range(0, 1000000))
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    const oedo::Scene scene = oedo::parse_scene(oedo::read_header(from).scene_toml, from + ":/scene");
    const oedo::Model model = oedo::Model::from_scene(scene);
    const double factor = oedo::NewtonOptions{}.floor_factor;
    const int count = oedo::snapshot_count(from);
    // Newton's own test: a residual counts against tolerance plus the floor (dofs nothing resists
    // have a floor near zero and a residual near zero, both far below the tolerance).
    const double tolerance = scene.solver.tolerance;
    const std::string worst_label = "max |g|/(tol+" + std::to_string(static_cast<int>(factor)) + "fl1)";
    std::printf("%-9s %10s %6s %12s %12s %12s %12s %12s", "snapshot", "P/P_o", "dofs", "max|g|", "max noise",
                "noise/fl1 50%", "noise/fl1 99%", "noise/fl1 max");
    for (const char* name : kind_name) std::printf(" %9s", (std::string("max ") + name).c_str());
    std::printf(" %12s %8s\n", worst_label.c_str(), "over");
    for (const int k : oedo::bench::parse_snapshot_list(snapshots, count)) {
      const oedo::State state = oedo::read_snapshot(from, k);
      if (!(state.box.length.x() > 0.0 && state.box.length.y() > 0.0))
        throw std::runtime_error("snapshot " + std::to_string(k) + ": the box is not periodic sideways");
      const double p = std::max(oedo::read_snapshot_attributes(from, k).at("pressure"), scene.pressure.first);
      const double pressure = p * model.P_o;
      const oedo::DofMap dofs = oedo::DofMap::build(state, model);
      const oedo::Enthalpy enthalpy(model, pressure, scene.solver.threads);
      const oedo::Evaluation ev = enthalpy.evaluate(state, dofs, oedo::Need::hessian);
      const oedo::ResidualScales scales = oedo::residual_scales(state, model, pressure);
      const Eigen::VectorXd g = oedo::relative_gradient(ev.gradient, dofs, scales);
      const Eigen::VectorXd floor1 = oedo::detail::roundoff_floor(state, dofs, ev, model, pressure, 1.0);
      const Eigen::VectorXd noise = oedo::detail::measured_gradient_noise(state, dofs, ev, enthalpy, shifts);
      // What Newton compares each residual with.
      const Eigen::VectorXd limit = (tolerance + factor * floor1.array()).matrix();
      std::vector<double> ratio;
      double worst = 0.0, worst_of_kind[kinds] = {};
      std::vector<int> over;
      const std::vector<int> kind = dof_kinds(dofs);
      for (int d = 0; d < dofs.size; ++d) {
        if (floor1[d] <= 0.0) continue;
        ratio.push_back(noise[d] / floor1[d]);
        if (kind[d] >= 0) worst_of_kind[kind[d]] = std::max(worst_of_kind[kind[d]], ratio.back());
        worst = std::max(worst, std::abs(g[d]) / limit[d]);
        if (std::abs(g[d]) > limit[d]) over.push_back(d);
      }
      std::printf("%-9d %10.4g %6d %12.3g %12.3g %12.3g %12.3g %12.3g", k, p, dofs.size, g.cwiseAbs().maxCoeff(),
                  noise.maxCoeff(), quantile(ratio, 0.5), quantile(ratio, 0.99),
                  ratio.empty() ? 0.0 : *std::max_element(ratio.begin(), ratio.end()));
      for (const double w : worst_of_kind) std::printf(" %9.3g", w);
      std::printf(" %12.3g %8zu\n", worst, over.size());
      std::sort(over.begin(), over.end(), [&](int a, int b) {
        return std::abs(g[a]) / limit[a] > std::abs(g[b]) / limit[b];
      });
      if (over.size() > static_cast<std::size_t>(listed)) over.resize(static_cast<std::size_t>(listed));
      for (int d : over)
        std::printf("    dof %d: |g| %.3g = %.2f x tolerance plus Newton's floor, %.2f x the measured noise\n", d,
                    std::abs(g[d]), std::abs(g[d]) / limit[d],
                    noise[d] > 0.0 ? std::abs(g[d]) / noise[d] : INFINITY);
      std::fflush(stdout);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_gradient_noise: %s\n", e.what());
    return 1;
  }
  return 0;
}
