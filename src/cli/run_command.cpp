// `oedo run`: the whole pressure protocol. One table row per pressure on stdout (a progress line on
// stderr when it is a terminal), /steps and a snapshot per pressure in the file, a checkpoint after
// every step whose time outweighs the file's copy (CheckpointPacer). Ctrl-C stops after the current
// step (exit 130; a second one at once); `--resume FILE` continues a stopped run and ends with the
// same results, bit for bit, as a run never stopped. A finished run with unsettled steps ends with
// UnsettledSteps (exit 3).
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <string>
#include <string_view>
#include <fmt/format.h>

#include "commands.hpp"
#include "oedo/build/initial_state.hpp"
#include "oedo/energy/terms.hpp"
#include "oedo/io/checkpoint_pacer.hpp"
#include "oedo/io/output_file.hpp"
#include "oedo/run/equilibrate.hpp"
#include "oedo/run/pressure_protocol.hpp"
#include "oedo/scene/scene_io.hpp"
#include "oedo/solve/lbfgs.hpp"
#include "scene_input.hpp"

namespace oedo::cli {
namespace {

/// The one scene key `--set` may change on `--resume`.
constexpr std::string_view kResumableKey = "solver.threads";

std::atomic<bool> g_stop_requested{false};
std::atomic<int> g_stop_signal{0};
// The first Ctrl-C (or SIGTERM) stops after the current pressure; a second one leaves at once. The
// file at the output path then holds the checkpoint of the last finished pressure, as after a
// kill, so --resume goes on from there. Only async-signal-safe calls here.
extern "C" void request_stop(int signal) {
  if (g_stop_requested.exchange(true)) {
    static const char now[] = "\n# interrupted within a pressure step: the file holds the steps up to its last "
                              "checkpoint; continue with oedo run --resume FILE\n";
    (void)!write(STDERR_FILENO, now, sizeof now - 1);
    _exit(128 + signal);
  }
  g_stop_signal = signal;
  static const char later[] = "\n# stopping after the current pressure step (again to stop at once)\n";
  (void)!write(STDERR_FILENO, later, sizeof later - 1);
}

struct RunOptions {
  SceneInput input;
  std::string solver;
  std::string output = "compaction.h5";
  std::string resume;
  int stop_after = 0;
  bool quiet = false;
  bool verbose = false;
};

/// The first non-finite number of a configuration or a report row, described, or "".
std::string find_non_finite(const State& s, const std::map<std::string, double>& row) {
  for (int i = 0; i < s.size(); ++i) {
    if (!s.position[i].allFinite()) return fmt::format("position of sphere {}", i);
    if (!s.orientation[i].coeffs().allFinite()) return fmt::format("orientation of sphere {}", i);
  }
  if (!std::isfinite(s.walls.bottom) || !std::isfinite(s.walls.top)) return "wall heights";
  if (!s.box.length.allFinite()) return "box lengths";
  for (const auto& [name, value] : row)
    if (!std::isfinite(value)) return "step column " + name;
  return "";
}

/// norm: the residual the stop rule reads, shown as resid_rel (largest) or resid_rms.
void print_header(ResidualNorm norm) {
  std::printf("%5s %11s %9s %9s %13s %7s %6s %6s %7s %10s %10s %5s %4s %5s %9s\n", "step", "P/P_o", "phi", "H[2a]",
              "H/E_o", "bonds", "+new", "-brk", "z_c", "overlap", norm == ResidualNorm::rms ? "resid_rms" : "resid_rel",
              "iter", "pass", "cert", "cpu[s]");
}

void print_row(const StepReport& r, ResidualNorm norm) {
  const Observables& o = r.observed;
  std::printf("%5d %11.5g %9.5f %9.4f %13.6g %7d %6d %6d %7.3f %10.3e %10.3e %5d %4d %5s %9.3f%s\n", r.step,
              r.pressure, o.phi, o.height, o.energy.total(), o.bonds, r.created, r.broken, o.contacts_per_particle(),
              o.max_overlap, relative_residual(r.last.residual, norm), r.iterations, r.passes,
              r.last.negative_modes < 0 ? "-" : (r.last.certified ? "yes" : "NO"), r.cpu_seconds,
              r.settled ? "" : ("  ! " + r.message).c_str());
  std::fflush(stdout);
}

void run(const RunOptions& opt) {
  // Before the file exists: a signal that arrives once it does is always this run's to handle.
  std::signal(SIGINT, request_stop);
  std::signal(SIGTERM, request_stop);
  Scene scene;
  State state;
  std::optional<OutputFile> file;
  int first_step = 0;
  std::string path = opt.output;
  if (!opt.resume.empty()) {
    if (!opt.input.file.empty() || !opt.solver.empty())
      throw InputError("--resume " + opt.resume +
                       ": the scene comes from the file; SCENE and --solver cannot be given with it");
    path = opt.resume;
    scene = parse_scene(read_header(path).scene_toml, path + ":/scene");
    // The thread count changes only the rounding of the sums (a run repeats bit for bit for a given
    // count), so a run may go on with the cores it now has; each step records its count (`threads`).
    for (const std::string& assignment : opt.input.overrides) {
      // A malformed assignment (no key) gets apply_override's own message.
      if (const auto key = override_key(assignment); !key.empty() && key != kResumableKey)
        throw InputError("--resume " + opt.resume + ": --set " + assignment +
                         ": the scene comes from the file; only " + std::string(kResumableKey) + " can change");
      apply_override(scene, assignment);
    }
    validate_scene(scene);
    file = OutputFile::open_existing(path);
    first_step = file->step_count();
    state = read_snapshot(path, -1);
  } else {
    scene = opt.input.load(opt.solver.empty() ? std::vector<std::string>{}
                                              : std::vector<std::string>{"solver.kind=" + opt.solver});
    const Model model = Model::from_scene(scene);
    state = build_initial_state(scene, model);
    if (model.loading == LoadingModel::slab) state.slab = slab_membership(state, model.a);
    file = OutputFile::create(path, make_header(scene), state);
    file->write_snapshot(0, state, {{"pressure", 0.0}, {"step", -1.0}});
  }
  CheckpointPacer pacer;
  auto checkpoint = [&] {
    const auto begin = CheckpointPacer::Clock::now();
    file->checkpoint();
    pacer.record(begin, CheckpointPacer::Clock::now());
  };
  if (opt.resume.empty()) checkpoint();
  const Model model = Model::from_scene(scene);
  const std::vector<double> pressures = pressure_steps(scene.pressure);
  const bool terminal = isatty(STDERR_FILENO) && !opt.quiet;

  if (!opt.quiet) {
    std::printf("# oedo run: N = %d, %zu pressure steps from %g to %g P_o, %s solver, writing %s%s\n", state.size(),
                pressures.size(), pressures.front(), pressures.back(),
                scene.solver.kind == SolverKind::newton  ? "newton"
                : scene.solver.kind != SolverKind::lbfgs ? "explicit"
                : ("lbfgs (" + std::string(lbfgs_library_name(scene.solver.lbfgs_library)) + ")").c_str(),
                path.c_str(), first_step > 0 ? fmt::format(" (resumed at step {})", first_step).c_str() : "");
    print_header(scene.solver.residual_norm);
  }
  const auto start = std::chrono::steady_clock::now();
  double cpu_total = 0.0;
  for (int k = first_step; k < static_cast<int>(pressures.size()); ++k) {
    if (terminal)
      std::fprintf(stderr, "\r[step %d/%zu] P/P_o = %.4g ...", k + 1, pressures.size(), pressures[k]);
    // A first step can run for many minutes: say where it is, twice a second at most.
    auto shown = std::chrono::steady_clock::now();
    const ProgressCallback progress = [&](const StepProgress& at) {
      const auto now = std::chrono::steady_clock::now();
      if (now - shown < std::chrono::milliseconds(500)) return;
      shown = now;
      const std::string where = at.residual >= 0.0 ? fmt::format("relative residual {:.3g}", at.residual)
                                                   : fmt::format("largest move {:.3g}", at.max_move);
      std::fprintf(stderr, "\r[step %d/%zu] P/P_o = %.4g: pass %d, %d iterations, %s\033[K", k + 1,
                   pressures.size(), pressures[k], at.pass, at.iterations, where.c_str());
    };
    // One line per bond pass: where a slow step spends its time.
    const PassCallback log_pass = [&](const PassReport& at) {
      if (terminal) std::fprintf(stderr, "\r\033[K");
      const MinimizeSummary& m = at.minimization;
      std::fprintf(stderr,
                   "# step %d (P/P_o = %.4g) pass %d: %d iterations, %d evaluations, %.3g s CPU, bonds +%d -%d; %s\n",
                   k, pressures[k], at.pass, m.iterations, m.evaluations, m.seconds, at.created, at.broken,
                   m.message.c_str());
    };
    StepReport report = equilibrate(state, model, pressures[k], scene.solver, terminal ? progress : ProgressCallback{},
                                    opt.verbose ? log_pass : PassCallback{});
    report.step = k;
    cpu_total += report.cpu_seconds;
    const auto row = report.columns();
    if (terminal) std::fprintf(stderr, "\r\033[K");
    const std::string bad = find_non_finite(state, row);
    if (!bad.empty()) {
      file->commit();
      throw std::runtime_error(fmt::format("non-finite value in the {} at step {} (P/P_o = {:g}); the {} steps before "
                                           "it are in {}",
                                           bad, k, pressures[k], k, path));
    }
    file->append_step(row);
    file->write_snapshot(k + 1, state, {{"pressure", pressures[k]}, {"step", double(k)}, {"phi", report.observed.phi}});
    if (pacer.due(CheckpointPacer::Clock::now())) checkpoint();
    if (!opt.quiet) print_row(report, scene.solver.residual_norm);
    const bool more = k + 1 < static_cast<int>(pressures.size());
    if (more && (g_stop_requested || (opt.stop_after > 0 && k + 1 - first_step >= opt.stop_after))) {
      file->commit();
      const std::string stopped = fmt::format("stopped after step {} of {}; continue with: oedo run --resume {}", k + 1,
                                              pressures.size(), path);
      std::printf("# %s\n", stopped.c_str());
      if (g_stop_requested) throw Interrupted(stopped, g_stop_signal);
      return;
    }
  }
  file->commit();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!opt.quiet) std::printf("# done: %.2f s wall, %.2f s CPU in the solver steps; wrote %s\n", wall, cpu_total, path.c_str());
  // Over the whole file, so that a resumed run reports the steps of its earlier parts too.
  const std::vector<double> settled = read_steps(path).at("settled");
  const auto unsettled = std::count(settled.begin(), settled.end(), 0.0);
  if (unsettled > 0)
    throw UnsettledSteps(fmt::format("{} of {} pressure steps ended unsettled (not converged; their messages are in "
                                     "the table, the column settled of /steps in {} is 0 for them)",
                                     unsettled, settled.size(), path));
}

}  // namespace

void add_run_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("run", "compact a scene: equilibrium at every pressure of its protocol");
  auto opt = std::make_shared<RunOptions>();
  opt->input.add_to(*cmd);
  cmd->add_option("--solver", opt->solver, "explicit | lbfgs | newton (same as --set solver.kind=...)")
      ->check(CLI::IsMember({"explicit", "lbfgs", "newton"}));
  cmd->add_option("-o,--output", opt->output, "output file (HDF5)")->capture_default_str();
  cmd->add_option("--resume", opt->resume, "continue a stopped run in this file");
  cmd->add_option("--stop-after", opt->stop_after, "stop cleanly after this many pressure steps, as Ctrl-C does")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("-q,--quiet", opt->quiet, "no table on stdout");
  cmd->add_flag("-v,--verbose", opt->verbose,
                "one line per bond pass on stderr: the minimization's iterations, evaluations, CPU and outcome, and "
                "the bonds the pass made and broke");
  cmd->callback([opt] { run(*opt); });
}

}  // namespace oedo::cli
