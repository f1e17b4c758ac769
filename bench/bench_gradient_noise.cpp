// How much of a stored state's residual force is rounding: the gradient at the state against the
// gradient of the same state shifted rigidly sideways, which a laterally periodic scene leaves
// exactly invariant, so any difference is rounding alone. Per snapshot it prints the measured noise
// against Newton's round-off floor at factor 1 (src/solve/roundoff_floor.hpp; Newton uses 32 times
// it), and every dof whose residual exceeds Newton's floor, with its residual over the measured
// noise: about 1 or below means the residual is rounding, well above 1 that it is not.
//   bench_gradient_noise --from run.h5 --snapshots 1,20,-1
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "oedo/energy/enthalpy.hpp"
#include "oedo/io/output_file.hpp"
#include "oedo/scene/scene_io.hpp"
#include "oedo/solve/newton.hpp"
#include "oedo/solve/residual.hpp"
#include "solve/roundoff_floor.hpp"

namespace {

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"oedo gradient noise: measured rounding of the residual force against Newton's floor estimate"};
  std::string from, snapshots = "1,-1";
  int shifts = 6;
  app.add_option("--from", from, "an oedo run output (a laterally periodic scene)")->required();
  app.add_option("--snapshots", snapshots, "comma-separated snapshot indices, -1 = last")->capture_default_str();
  app.add_option("--shifts", shifts, "rigid lateral shifts measured (the noise is their largest difference)")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    const oedo::Scene scene = oedo::parse_scene(oedo::read_header(from).scene_toml, from + ":/scene");
    const oedo::Model model = oedo::Model::from_scene(scene);
    const double factor = oedo::NewtonOptions{}.floor_factor;
    const int count = oedo::snapshot_count(from);
    const std::string worst_label = "max |g|/(" + std::to_string(static_cast<int>(factor)) + "fl1)";
    std::printf("%-9s %10s %6s %12s %12s %12s %12s %12s %12s %8s\n", "snapshot", "P/P_o", "dofs", "max|g|",
                "max noise", "noise/fl1 50%", "noise/fl1 99%", "noise/fl1 max", worst_label.c_str(), "over");
    std::stringstream list(snapshots);
    for (std::string item; std::getline(list, item, ',');) {
      int k = std::stoi(item);
      if (k < 0) k += count;
      if (k < 0 || k >= count) throw std::runtime_error("--snapshots: " + item + " is not a snapshot");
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
      Eigen::VectorXd noise = Eigen::VectorXd::Zero(dofs.size);
      for (int s = 0; s < shifts; ++s) {
        // Irregular shifts within half a diameter either way: the coordinates round differently
        // but keep their magnitude, and with it the size of their rounding.
        const double fx = std::fmod(0.3711 + 0.6180339887 * s, 1.0) - 0.5;
        const double fy = std::fmod(0.137 + 0.4142135624 * s, 1.0) - 0.5;
        oedo::State shifted = state;
        for (auto& x : shifted.position) {
          x.x() += fx * 2.0 * model.a;
          x.y() += fy * 2.0 * model.a;
        }
        const oedo::Evaluation e = enthalpy.evaluate(shifted, dofs, oedo::Need::gradient);
        noise = noise.cwiseMax((oedo::relative_gradient(e.gradient, dofs, scales) - g).cwiseAbs());
      }
      std::vector<double> ratio;
      double worst = 0.0;
      std::vector<int> over;
      for (int d = 0; d < dofs.size; ++d) {
        if (floor1[d] <= 0.0) continue;
        ratio.push_back(noise[d] / floor1[d]);
        worst = std::max(worst, std::abs(g[d]) / (factor * floor1[d]));
        if (std::abs(g[d]) > factor * floor1[d]) over.push_back(d);
      }
      std::printf("%-9d %10.4g %6d %12.3g %12.3g %12.3g %12.3g %12.3g %12.3g %8zu\n", k, p, dofs.size,
                  g.cwiseAbs().maxCoeff(), noise.maxCoeff(), quantile(ratio, 0.5), quantile(ratio, 0.99),
                  ratio.empty() ? 0.0 : *std::max_element(ratio.begin(), ratio.end()), worst, over.size());
      for (int d : over)
        std::printf("    dof %d: |g| %.3g = %.2f x Newton's floor, %.2f x the measured noise\n", d, std::abs(g[d]),
                    std::abs(g[d]) / (factor * floor1[d]), noise[d] > 0.0 ? std::abs(g[d]) / noise[d] : INFINITY);
      std::fflush(stdout);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_gradient_noise: %s\n", e.what());
    return 1;
  }
  return 0;
}
