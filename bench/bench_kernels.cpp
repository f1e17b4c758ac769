// Benchmark of the kernels one Newton iteration is made of, on real configurations: enthalpy value,
// gradient and Hessian evaluations (with ns per bond and per contact), the triplets-to-matrix step,
// CHOLMOD's symbolic analysis and numeric factorization (with its flop rate). Prints one table row per state, each time a
// median over --repeat runs.
//   bench_kernels                         the default scene's fresh sediment
//   bench_kernels --from compaction.h5 --snapshots 1,20,40,61
//                                         snapshots of an `oedo run` output (states at several P)
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <stdexcept>
#include <string>

#include "oedo/build/initial_state.hpp"
#include "oedo/energy/enthalpy.hpp"
#include "oedo/io/output_file.hpp"
#include "oedo/scene/scene_io.hpp"
#include "oedo/solve/blas_library.hpp"
#include "oedo/solve/heap_tuning.hpp"
#include "oedo/solve/newton.hpp"
#include "solve/cholmod_wrap.hpp"
#include "solve/serial_regions.hpp"
#include "snapshot_list.hpp"
#include "timing.hpp"

namespace {

using oedo::bench::median;
using oedo::bench::time_median;

/// One combination of the settings measured in turn.
struct Setting {
  std::string relax;
  int threads = 1;
  bool inline_regions = true;
  bool permuted_lower = true;
  int own_numeric = 0;  ///< threads of oedo's own numeric factorization, 0 = CHOLMOD's
  int panel_width = oedo::detail::SupernodalNumeric::default_panel_width;  ///< of the own one
};

struct Row {
  std::string label;
  double pressure = 0.0;
  Setting setting;  ///< what it was measured with
  int dofs = 0, bonds = 0, contacts = 0, nnz = 0;
  double value = 0.0, past_limit = 0.0, gradient = 0.0, hessian = 0.0, matrix = 0.0, analyse = 0.0, factorize = 0.0;
  double certify = 0.0, zero_modes = 0.0;  ///< Newton's certification of a minimum; its zero-mode count
  double factor_nnz = 0.0;  ///< nonzeros of L
  double flops = 0.0;       ///< of one numeric factorization, CHOLMOD's count from the analysis
};

/// The fill-reducing ordering: "default" (oedo's, METIS: cholmod_wrap.cpp), "cholmod" (CHOLMOD's own
/// choice: AMD, and METIS too where AMD fills badly), or one method forced.
void set_ordering(cholmod_common* c, const std::string& ordering) {
  if (ordering == "default") return;
  if (ordering == "cholmod") {
    c->nmethods = 0;
    return;
  }
  c->nmethods = 1;
  c->method[0].ordering = ordering == "amd"      ? CHOLMOD_AMD
                          : ordering == "metis"  ? CHOLMOD_METIS
                          : ordering == "nesdis" ? CHOLMOD_NESDIS
                                                 : CHOLMOD_NATURAL;
  c->postorder = 1;
}

/// CHOLMOD's supernodal amalgamation: "default" (oedo's, cholmod_wrap.cpp) or "n0,n1,n2/z0,z1,z2"
/// for common->nrelax and common->zrelax (how many explicit zeros a merged supernode may hold: more
/// zeros, fewer and larger dense blocks for BLAS).
void set_relax(cholmod_common* c, const std::string& relax) {
  if (relax == "default") return;
  double n[3], z[3];
  if (std::sscanf(relax.c_str(), "%lf,%lf,%lf/%lf,%lf,%lf", &n[0], &n[1], &n[2], &z[0], &z[1], &z[2]) != 6)
    throw std::invalid_argument("--relax: '" + relax + "' is not default or n0,n1,n2/z0,z1,z2");
  for (int i = 0; i < 3; ++i) {
    c->nrelax[i] = static_cast<size_t>(n[i]);
    c->zrelax[i] = z[i];
  }
}

Row measure(const std::string& label, const oedo::State& state, const oedo::Model& model, double p, int repeat,
            const std::string& ordering, const Setting& setting, bool evaluations_only) {
  const int threads = setting.threads;
  const std::string& relax = setting.relax;
  const bool permuted_lower = setting.permuted_lower;
  const oedo::DofMap dofs = oedo::DofMap::build(state, model);
  const oedo::Enthalpy enthalpy(model, p * model.P_o, threads);
  Row row;
  row.label = label;
  row.setting = setting;
  row.setting.inline_regions = oedo::detail::serial_regions_inline();
  row.pressure = p;
  row.dofs = dofs.size;
  row.bonds = state.bonds.size();
  oedo::Evaluation ev;
  row.value = time_median(repeat, [&] { ev = enthalpy.evaluate(state, dofs, oedo::Need::value); });
  row.contacts = ev.contacts + ev.wall_contacts;
  if (model.hard_limit && state.size() >= 2) {
    // A trial past the hard limit, as a halved Newton step meets it: sphere 1 pressed into sphere 0.
    oedo::State past = state;
    past.position[1] = past.position[0] + Eigen::Vector3d(2.0 * model.a - 1.5 * model.delta_max, 0.0, 0.0);
    row.past_limit = time_median(repeat, [&] { enthalpy.evaluate(past, dofs, oedo::Need::value); });
  }
  row.gradient = time_median(repeat, [&] { ev = enthalpy.evaluate(state, dofs, oedo::Need::gradient); });
  if (evaluations_only) return row;  // the L-BFGS kernels; the rest is Newton's and costs seconds per state
  row.hessian = time_median(repeat, [&] { ev = enthalpy.evaluate(state, dofs, oedo::Need::hessian); });
  Eigen::SparseMatrix<double> h;
  row.matrix = time_median(repeat, [&] { h = oedo::detail::upper_from_triplets(ev.triplets, dofs.size, threads); });
  row.nnz = static_cast<int>(h.nonZeros());

  // Factorize H + mu I with a shift large enough to be positive definite (as Newton's first try
  // often is): the cost does not depend on the values, only on the pattern.
  oedo::detail::CholmodCommon common(true);
  set_ordering(common.get(), ordering);
  set_relax(common.get(), relax);
  oedo::detail::UpperBlockMatrix matrix(common.get());
  matrix.update_pattern(h, dofs.groups());
  const Eigen::VectorXd shift = Eigen::VectorXd::Constant(dofs.size, 10.0 * model.k_c);
  matrix.fill(h, Eigen::VectorXd(), std::vector<char>(dofs.size, 0), shift);
  row.analyse = time_median(repeat, [&] {
    oedo::detail::CholmodFactor f(common.get());
    f.analyze(matrix.get());
  });
  oedo::detail::CholmodFactor factor(common.get());
  factor.keep_permuted_lower(permuted_lower);
  factor.use_own_numeric(setting.own_numeric);
  factor.set_panel_width(setting.panel_width);
  factor.analyze(matrix.get());
  row.factorize = time_median(repeat, [&] { factor.factorize(matrix.get()); });
  row.factor_nnz = static_cast<double>(common.get()->lnz);
  row.flops = common.get()->fl;
  // What Newton adds at a minimum: the certification (a supernodal LL' of the Jacobi-scaled H plus
  // a shift, with its own analysis) after each minimization, and once per step the zero-mode count
  // (an evaluation and a simplicial LDL' besides). Both at the stored state, which at a settled
  // step is a certified minimum, as in a run.
  const oedo::NewtonOptions newton;
  row.certify = time_median(repeat, [&] {
    oedo::hessian_inertia(h, newton.certify_shift, {}, newton.certify_floor, nullptr, oedo::InertiaCount::negative);
  });
  row.zero_modes = time_median(repeat, [&] { oedo::count_zero_modes(state, dofs, enthalpy, newton); });
  return row;
}

void print_header() {
  std::printf("%-14s %3s %9s %6s %7s %8s %9s %10s %9s %10s %10s %8s %8s %9s %10s %10s %10s %8s %11s %13s %-9s %6s %6s %3s %s\n", "state", "thr", "P/P_o", "dofs",
              "bonds", "contacts", "nnz(H)", "value[ms]", "past[ms]", "grad[ms]", "hess[ms]", "ns/bond", "ns/cont",
              "matrix[ms]", "analyse[ms]", "factor[ms]", "nnz(L)", "GFlop/s", "certify[ms]", "zeromodes[ms]", "relax", "inline", "plower", "own", "panel");
}

void print(const Row& r) {
  // ns per bond and per contact: of the gradient evaluation, with the other one's share unknown, so
  // each is the whole time divided by its count (an upper bound on either).
  std::printf("%-14s %3d %9.3g %6d %7d %8d %9d %10.3f %9.3f %10.3f %10.3f %8.1f %8.1f %9.3f %10.3f %10.3f %10.0f %8.2f %11.3f %13.3f %-9s %6d %6d %3d %d\n",
              r.label.c_str(), r.setting.threads, r.pressure, r.dofs, r.bonds, r.contacts, r.nnz, 1e3 * r.value, 1e3 * r.past_limit, 1e3 * r.gradient,
              1e3 * r.hessian, r.bonds ? 1e9 * r.gradient / r.bonds : 0.0,
              r.contacts ? 1e9 * r.gradient / r.contacts : 0.0, 1e3 * r.matrix, 1e3 * r.analyse, 1e3 * r.factorize, r.factor_nnz,
              r.factorize > 0.0 ? 1e-9 * r.flops / r.factorize : 0.0, 1e3 * r.certify, 1e3 * r.zero_modes,
              r.setting.relax.c_str(), r.setting.inline_regions ? 1 : 0, r.setting.permuted_lower ? 1 : 0,
              r.setting.own_numeric, r.setting.panel_width);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  oedo::keep_freed_heap_memory();
  CLI::App app{"oedo kernel benchmark: evaluations, assembly and CHOLMOD on real configurations"};
  std::string file, from;
  std::vector<std::string> overrides;
  std::string snapshots = "1,20,40,-1";
  int repeat = 21;
  std::string ordering = "default";
  std::vector<int> threads{1};
  std::vector<std::string> relax{"default"};
  app.add_option("SCENE", file, "scene file; none = the default scene (ignored with --from)");
  app.add_option("--set", overrides, "scene override KEY=VALUE");
  app.add_option("--from", from, "an oedo run output: benchmark its snapshots instead of a fresh build");
  app.add_option("--snapshots", snapshots, "with --from: comma-separated snapshot indices, -1 = last")
      ->capture_default_str();
  app.add_option("--repeat", repeat, "runs per kernel (median reported)")->capture_default_str();
  app.add_option("--ordering", ordering,
                 "fill-reducing ordering: default (oedo's: METIS) | cholmod (its own choice) | amd | metis | nesdis | "
                 "natural")
      ->check(CLI::IsMember({"default", "cholmod", "amd", "metis", "nesdis", "natural"}))
      ->capture_default_str();
  app.add_option("--threads", threads, "thread counts of the bond and core terms, each measured in turn (1 2: "
                 "side by side)")
      ->capture_default_str();
  app.add_option("--relax", relax, "CHOLMOD supernode amalgamation, each measured in turn: default (oedo's: "
                 "8,32,96/0.8,0.1,0.05) | n0,n1,n2/z0,z1,z2 (nrelax, zrelax; CHOLMOD's own 4,16,48/0.8,0.1,0.05)")
      ->capture_default_str();
  std::vector<int> inline_regions{1};
  app.add_option("--inline-regions", inline_regions,
                 "OpenMP regions of one thread (CHOLMOD's) run as plain calls (1) or by libgomp (0), each measured in "
                 "turn (serial_regions.hpp)")
      ->capture_default_str();
  std::vector<int> permuted_lower{1};
  app.add_option("--permuted-lower", permuted_lower,
                 "the factorization from tril(P A P') kept between calls (1) or from CHOLMOD's own transpose at "
                 "every call (0), each measured in turn (permuted_lower.hpp)")
      ->capture_default_str();
  std::vector<int> own_numeric{0};
  app.add_option("--own-numeric", own_numeric,
                 "the supernodal numeric factorization by CHOLMOD (0) or by oedo's own on that many threads "
                 "(supernodal_numeric.hpp), each measured in turn")
      ->capture_default_str();
  std::vector<int> panel_width{oedo::detail::SupernodalNumeric::default_panel_width};
  app.add_option("--panel-width", panel_width,
                 "the own numeric factorization splits supernodes of at least twice this many columns into panels "
                 "of width [w, 2w) that threads share, each measured in turn")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  bool evaluations_only = false;
  app.add_flag("--evaluations-only", evaluations_only,
               "value and gradient alone (L-BFGS's kernels); the other columns print 0");
  CLI11_PARSE(app, argc, argv);
  try {
    std::printf("# blas: %s\n", oedo::blas_description().c_str());
    print_header();
    // Every combination of the settings, measured in turn on each state.
    std::vector<Setting> settings;
    for (const std::string& r : relax)
      for (int t : threads)
        for (int on : inline_regions)
          for (int pl : permuted_lower)
            for (int own : own_numeric)
              for (int w : panel_width) settings.push_back({r, t, on != 0, pl != 0, own, w});
    auto measure_all = [&](const std::string& label, const oedo::State& state, const oedo::Model& model, double p) {
      for (const Setting& setting : settings) {
        oedo::detail::set_serial_regions_inline(setting.inline_regions);
        print(measure(label, state, model, p, repeat, ordering, setting, evaluations_only));
      }
    };
    if (from.empty()) {
      const oedo::Scene scene =
          oedo::load_scene(file.empty() ? std::nullopt : std::optional<std::filesystem::path>(file), overrides);
      const oedo::Model model = oedo::Model::from_scene(scene);
      measure_all("fresh build", oedo::build_initial_state(scene, model), model, scene.pressure.first);
      return 0;
    }
    const oedo::Scene scene = oedo::parse_scene(oedo::read_header(from).scene_toml, from + ":/scene");
    const oedo::Model model = oedo::Model::from_scene(scene);
    const int count = oedo::snapshot_count(from);
    for (const int k : oedo::bench::parse_snapshot_list(snapshots, count)) {
      const double p = oedo::read_snapshot_attributes(from, k).at("pressure");
      measure_all("snapshot " + std::to_string(k), oedo::read_snapshot(from, k), model,
                  p > 0.0 ? p : scene.pressure.first);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_kernels: %s\n", e.what());
    return 1;
  }
  return 0;
}
