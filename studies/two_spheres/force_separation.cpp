// Two spheres pulled apart along their axis, from contact to rupture, under displacement control
// (paper Sec. III and Fig. 3). Everything physical is oedo's: the scene, the pins, the bond pass, the
// enthalpy and its derivatives. What this program adds is the loading path: the centre distance d
// is imposed along z, and at every d the state is settled the way oedo settles a pressure step
// (relax, bond pass, until a pass changes nothing).
//
// Variants (--variant):
//   frozen     nothing relaxes: pure axial traction of the as-built pair (the paper's reading).
//   relaxed    both rotations and the lateral position of sphere 1 are minimized at every d.
//   rotations  both rotations are minimized; sphere 1 stays on the axis.
// oedo's minimize_newton cannot be used for the last two: it relaxes every translation and pins
// only the global ones, so it would let d relax too. The minimization here is therefore a small
// Levenberg-Marquardt Newton over the chosen dofs, on the gradient and Hessian of oedo's
// Enthalpy. --newton-check compares it with minimize_newton under the equivalent force control
// (a slab load equal to the measured force), which oedo's Newton can do.
//
// Output, in the units of MODEL.md: lengths in 2a, forces in k l_o (= pi a^2 P_o, so a force is
// also the pressure P/P_o that would balance it on one sphere), energies in E_o.
#include <CLI/CLI.hpp>
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "oedo/build/initial_state.hpp"
#include "oedo/energy/dof_map.hpp"
#include "oedo/energy/enthalpy.hpp"
#include "oedo/energy/terms.hpp"
#include "oedo/model/bond_pass.hpp"
#include "oedo/model/model.hpp"
#include "oedo/scene/errors.hpp"
#include "oedo/scene/scene_io.hpp"
#include "oedo/solve/newton.hpp"

namespace {

using namespace oedo;

enum class Variant { frozen, relaxed, rotations };

struct Options {
  std::string scene_file;
  std::vector<std::string> overrides;
  std::string variant = "frozen";
  int seeds = 1;
  int first_seed = 1;
  int steps = 400;          ///< grid steps over [2a, 2a + 1.02 l_max]
  bool break_only = false;  ///< bond passes without creation
  bool contact_only = false;
  std::string curve_path, summary_path, newton_check_path;
};

/// What one configuration looks like from outside.
struct Measure {
  int bonds = 0;
  double force = 0.0;    ///< -dH/dz_1: axial force on sphere 1, repulsive positive [k l_o]
  double energy = 0.0;   ///< bond energy [E_o]
  double longest = 0.0;  ///< longest bond [2a]
  double lateral = 0.0;  ///< lateral offset of sphere 1 from the axis [2a]
  /// Rotation vector of each sphere from its as-built orientation [rad]: both turning the same way
  /// about x slides the facing surfaces past each other, which no relative rotation would show.
  Eigen::Vector3d rotation[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
};

Measure measure(const State& s, const Model& m, const Enthalpy& enthalpy) {
  const DofMap dofs = DofMap::build(s, m);
  const Evaluation ev = enthalpy.evaluate(s, dofs, Need::gradient);
  Measure r;
  r.bonds = s.bonds.size();
  r.force = -ev.gradient[dofs.translation[1] + 2] / (m.k * m.l_o);
  r.energy = ev.energy.bonds / m.E_o;
  for (const Bond& b : s.bonds.bonds()) r.longest = std::max(r.longest, bond_length(s, b, m.a));
  r.lateral = (s.position[1] - s.position[0]).head<2>().norm();
  for (int i = 0; i < 2; ++i) {  // as built, every orientation is the identity
    const Eigen::AngleAxisd turn(s.orientation[i]);
    r.rotation[i] = turn.angle() * turn.axis();
  }
  return r;
}

double longest_bond(const State& s, const Model& m) {
  double l = 0.0;
  for (const Bond& b : s.bonds.bonds()) l = std::max(l, bond_length(s, b, m.a));
  return l;
}

/// Imposes the axial centre distance; sphere 0 is the fixed reference.
void set_separation(State& s, double d) { s.position[1].z() = s.position[0].z() + d; }

/// Minimizes the enthalpy over the rotations (and the lateral position of sphere 1) at fixed d and
/// bond topology. Levenberg-Marquardt: (H + mu D) p = -g with the smallest workable mu, so the
/// step is Newton's near a minimum and still downhill at a saddle. The as-built pair at contact is
/// one: its bonds are compressed, and turning both spheres the same way about a lateral axis slides
/// the facing surfaces past each other and lengthens them (README, "Fig. 3").
class Relaxer {
 public:
  Relaxer(const Model& m, bool lateral) : m_(m), enthalpy_(m, 0.0), lateral_(lateral) {}

  struct Result {
    int iterations = 0;
    double residual = 0.0;   ///< largest force / (k l_o) or torque / (a k l_o) over the free dofs
    bool converged = true;
    bool saddle = false;     ///< reduced Hessian has a clearly negative eigenvalue at the end
  };

  Result operator()(State& s) const {
    Result res;
    double mu = 1e-6;
    for (; res.iterations < kMaxIterations; ++res.iterations) {
      const DofMap dofs = DofMap::build(s, m_);
      std::vector<int> free;
      std::vector<double> len;  // a dof's length scale: 1 for a centre, a for a rotation
      for (int r : dofs.rotation)
        if (r >= 0)
          for (int c = 0; c < 3; ++c) free.push_back(r + c), len.push_back(m_.a);
      if (lateral_)
        for (int c = 0; c < 2; ++c) free.push_back(dofs.translation[1] + c), len.push_back(1.0);
      if (free.empty()) return res;
      const int n = static_cast<int>(free.size());

      const Evaluation ev = enthalpy_.evaluate(s, dofs, Need::hessian);
      const Eigen::MatrixXd h_full = Eigen::MatrixXd(ev.hessian(dofs.size));
      Eigen::MatrixXd h(n, n);
      Eigen::VectorXd g(n);
      res.residual = 0.0;
      for (int u = 0; u < n; ++u) {
        g[u] = ev.gradient[free[u]];
        for (int v = 0; v < n; ++v) h(u, v) = h_full(free[u], free[v]);
        res.residual = std::max(res.residual, std::abs(g[u]) / (len[u] * m_.k * m_.l_o));
      }
      if (res.residual <= kTolerance) {
        res.saddle = has_negative_mode(h, len);
        return res;
      }

      const double e0 = ev.energy.total();
      bool accepted = false;
      for (int trial = 0; trial < 80 && !accepted; ++trial) {
        Eigen::MatrixXd a = h;
        for (int u = 0; u < n; ++u) a(u, u) += mu * std::max(std::abs(h(u, u)), 1e-3 * m_.k * len[u] * len[u]);
        Eigen::LLT<Eigen::MatrixXd> llt(a);
        if (llt.info() != Eigen::Success) {
          mu = std::max(10.0 * mu, 1e-8);
          continue;
        }
        const Eigen::VectorXd p = llt.solve(-g);
        double move = 0.0;  // largest displacement of a centre or a pin
        for (int u = 0; u < n; ++u) move = std::max(move, std::abs(p[u]) * len[u]);
        if (move > kMaxMove) {  // keep steps small enough for the quadratic model to mean something
          mu = std::max(10.0 * mu, 1e-8);
          continue;
        }
        Eigen::VectorXd step = Eigen::VectorXd::Zero(dofs.size);
        for (int u = 0; u < n; ++u) step[free[u]] = p[u];
        State t = s;
        apply_step(t, dofs, step);
        const double e1 = enthalpy_.evaluate(t, dofs, Need::value).energy.total();
        // Near the minimum the decrease is below round-off: accept what does not rise above it.
        if (e1 <= e0 + 1e-14 * std::max(1.0, std::abs(e0))) {
          s = std::move(t);
          mu = std::max(mu / 10.0, 1e-12);
          accepted = true;
        } else {
          mu = std::max(10.0 * mu, 1e-8);
        }
      }
      if (!accepted) break;
    }
    res.converged = false;
    return res;
  }

 private:
  /// Eigenvalues of D^-1/2 H D^-1/2 (D: k len^2) below -1e-8: the exact zero mode (the pair
  /// spinning rigidly about z) sits at round-off and does not count.
  bool has_negative_mode(const Eigen::MatrixXd& h, const std::vector<double>& len) const {
    Eigen::MatrixXd scaled = h;
    for (int u = 0; u < h.rows(); ++u)
      for (int v = 0; v < h.cols(); ++v) scaled(u, v) /= m_.k * len[u] * len[v];
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(scaled, Eigen::EigenvaluesOnly);
    return eig.eigenvalues().minCoeff() < -1e-8;
  }

  static constexpr int kMaxIterations = 500;
  static constexpr double kTolerance = 1e-10;
  static constexpr double kMaxMove = 0.05;  // a/10
  Model m_;
  Enthalpy enthalpy_;
  bool lateral_;
};

struct Totals {
  int broken = 0, created = 0;
  double dissipated = 0.0;  ///< [simulation units]
  int relax_failures = 0, saddles = 0;
};

/// One configuration at fixed d: relax, bond pass, until a pass changes nothing (MODEL.md,
/// "Equilibrium at one pressure"). Breaking is every bond over l_max (scene bonds.breaking).
struct Settler {
  const Model& m;
  std::optional<Relaxer> relax;
  bool break_only;

  void relax_only(State& s, Totals& t) const {
    if (!relax) return;
    const Relaxer::Result r = (*relax)(s);
    t.relax_failures += r.converged ? 0 : 1;
    t.saddles += r.saddle ? 1 : 0;
  }
  /// Returns the bonds broken and created at this d.
  BondPassReport settle(State& s, Totals& t) const {
    BondPassReport here;
    relax_only(s, t);
    for (int pass = 0; pass < 1000; ++pass) {
      const BondPassReport r = break_only ? break_bonds(s, m) : bond_pass(s, m);
      here.broken += r.broken;
      here.created += r.created;
      here.dissipated += r.dissipated;
      if (!r.changed()) break;
      relax_only(s, t);
    }
    t.broken += here.broken;
    t.created += here.created;
    t.dissipated += here.dissipated;
    return here;
  }
};

/// The paper's "brought into contact, then released": oedo's Newton relaxes the as-built pair at
/// zero load and fixed bonds, with or without rotations, and reports where it comes to rest.
struct Released {
  double d = 0.0;        ///< centre distance [2a]
  double energy = 0.0;   ///< bond + core energy [E_o]
  double lateral = 0.0;  ///< lateral offset of sphere 1 from the initial axis z [2a]; with rotations
                         ///< free a rigid turn of the pair (a zero mode) changes it, so it is kept frozen only
  bool certified = false;
};

struct Summary {
  int bonds_contact = 0;
  double mean_length_contact = 0.0;  ///< [2a]
  double force_contact = 0.0;        ///< after the settle at d = 2a [k l_o]
  double force_max = 0.0;            ///< largest attraction, positive [k l_o]
  double d_force_max = 0.0;
  double d_first_break = 0.0, d_last_bond = 0.0;
  Totals totals;
  Released released_frozen, released_free;
  double seconds = 0.0;  ///< CPU time of the seed
};

void write_row(std::FILE* f, std::uint64_t seed, const char* kind, double d, const Measure& x,
               const BondPassReport& pass) {
  if (!f) return;
  std::fprintf(f, "%llu,%s,%.12g,%d,%.12g,%.12g,%d,%d,%.12g,%.6g", static_cast<unsigned long long>(seed), kind, d,
               x.bonds, x.force, x.energy, pass.broken, pass.created, x.longest, x.lateral);
  for (const auto& r : x.rotation) std::fprintf(f, ",%.6g,%.6g,%.6g", r.x(), r.y(), r.z());
  std::fprintf(f, "\n");
}

/// oedo's own Newton on the force-controlled twin of a displacement-controlled state: from the
/// as-built orientations on the axis, the pair is pulled by a slab load equal to the force the
/// Relaxer measured at d. If both solvers are right, Newton ends at the same axial distance d.
void newton_check(std::FILE* f, std::uint64_t seed, const State& relaxed, const Model& m, double d,
                  const Measure& x) {
  State s = relaxed;
  for (auto& q : s.orientation) q = Eigen::Quaterniond::Identity();
  s.position[1].head<2>() = s.position[0].head<2>();
  set_separation(s, d);
  s.slab = slab_membership(s, m.a);
  // Slab: the bottom sphere feels +pi a^2 P along z. A pull (force < 0) is a negative pressure.
  const double pressure = x.force * m.k * m.l_o / (std::numbers::pi * m.a * m.a);
  const Enthalpy enthalpy(m, pressure);
  const DofMap dofs = DofMap::build(s, m);
  const MinimizeSummary sum = minimize_newton(s, dofs, enthalpy, NewtonOptions{});
  const Measure y = measure(s, m, Enthalpy(m, 0.0));
  std::fprintf(f, "%llu,%.12g,%.12g,%.12g,%.12g,%.12g,%.6g,%.6g,%s,%s,%d\n", static_cast<unsigned long long>(seed), d,
               x.force, s.position[1].z() - s.position[0].z(), x.energy, y.energy, x.lateral, y.lateral,
               to_string(sum.termination), sum.certified ? "yes" : "no", sum.iterations);
}

Released release(const State& built, const Model& m, bool rotations) {
  State s = built;
  DofMap dofs = DofMap::build(s, m);
  if (!rotations) {  // translations come first in a DofMap (dof_map.cpp): keep only them
    dofs.rotation.assign(s.size(), -1);
    dofs.size = 3 * s.size();
  }
  const MinimizeSummary sum = minimize_newton(s, dofs, Enthalpy(m, 0.0), NewtonOptions{});
  Released r;
  r.d = (s.position[1] - s.position[0]).norm();
  r.lateral = (s.position[1] - s.position[0]).head<2>().norm();
  r.energy = sum.enthalpy / m.E_o;
  r.certified = sum.certified;
  return r;
}

Summary run_seed(const Scene& scene, const Options& opt, Variant variant, std::FILE* curve, std::FILE* check) {
  const Model m = Model::from_scene(scene);
  State s = build_initial_state(scene, m);  // the two spheres at contact, with the first bond pass
  const Enthalpy enthalpy(m, 0.0);
  const double d0 = (s.position[1] - s.position[0]).norm();
  Summary sum;
  sum.bonds_contact = s.bonds.size();
  for (const Bond& b : s.bonds.bonds()) sum.mean_length_contact += bond_length(s, b, m.a);
  if (sum.bonds_contact > 0) sum.mean_length_contact /= sum.bonds_contact;
  sum.released_frozen = release(s, m, false);
  sum.released_free = release(s, m, true);
  if (opt.contact_only) return sum;

  Settler settler{m, std::nullopt, opt.break_only};
  if (variant != Variant::frozen) settler.relax.emplace(m, variant == Variant::relaxed);
  Totals& totals = sum.totals;
  auto record = [&](const char* kind, double d, const State& st, const BondPassReport& pass) {
    const Measure x = measure(st, m, enthalpy);
    write_row(curve, scene.seed, kind, d, x, pass);
    if (-x.force > sum.force_max) sum.force_max = -x.force, sum.d_force_max = d;
    if (x.bonds > 0) sum.d_last_bond = d;
    if (pass.broken > 0 && sum.totals.broken == pass.broken) sum.d_first_break = d;  // the first breaking pass
    return x;
  };

  double d = d0;
  sum.force_contact = record("grid", d, s, settler.settle(s, totals)).force;
  const double d_end = d0 + 1.02 * m.l_max;
  const double step = (d_end - d0) / opt.steps;
  for (int k = 1; k <= opt.steps; ++k) {
    const double target = d0 + k * step;
    BondPassReport at_target;
    for (;;) {
      State t = s;
      set_separation(t, target);
      settler.relax_only(t, totals);
      if (longest_bond(t, m) <= m.l_max) {
        s = std::move(t);
        d = target;
        break;
      }
      // A bond passes l_max before the target: bisect for the last d at which all bonds hold,
      // which is where the force peaks (the sup of the sawtooth, not a grid sample of it).
      double lo = d, hi = target;
      State s_lo = s, s_hi = std::move(t);
      while (hi - lo > 1e-10) {
        const double mid = 0.5 * (lo + hi);
        State u = s_lo;
        set_separation(u, mid);
        settler.relax_only(u, totals);
        if (longest_bond(u, m) <= m.l_max) lo = mid, s_lo = std::move(u);
        else hi = mid, s_hi = std::move(u);
      }
      record("before_break", lo, s_lo, BondPassReport{});
      s = std::move(s_hi);
      d = hi;
      record("after_break", d, s, settler.settle(s, totals));
    }
    const Measure x = record("grid", d, s, at_target);
    // A few force-controlled twins on the elastic traction branch, for the first seed only.
    if (check && variant == Variant::relaxed && scene.seed == static_cast<std::uint64_t>(opt.first_seed) &&
        totals.broken == 0 && x.force < -1e-3 && k % 20 == 0)
      newton_check(check, scene.seed, s, m, d, x);
  }
  if (totals.relax_failures > 0 || totals.saddles > 0)
    std::fprintf(stderr, "seed %llu: %d relaxations did not converge, %d ended at a saddle\n",
                 static_cast<unsigned long long>(scene.seed), totals.relax_failures, totals.saddles);
  return sum;
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  CLI::App app{"Two spheres in traction from contact to rupture (paper Fig. 3), displacement controlled"};
  app.add_option("scene", opt.scene_file, "scene TOML (initial.kind must be two_spheres)");
  app.add_option("--set", opt.overrides, "override a scene key, key=value (repeatable)");
  app.add_option("--variant", opt.variant, "frozen | relaxed | rotations")
      ->check(CLI::IsMember({"frozen", "relaxed", "rotations"}));
  app.add_option("--seeds", opt.seeds, "number of pin seeds")->check(CLI::PositiveNumber);
  app.add_option("--first-seed", opt.first_seed, "first seed; seeds are first .. first + seeds - 1");
  app.add_option("--steps", opt.steps, "grid steps of d over [2a, 2a + 1.02 l_max]")->check(CLI::PositiveNumber);
  app.add_flag("--break-only", opt.break_only, "bond passes break but never create");
  app.add_flag("--contact-only", opt.contact_only, "only count the bonds at contact");
  app.add_option("--curve", opt.curve_path, "CSV of the force-separation rows");
  app.add_option("--summary", opt.summary_path, "CSV, one row per seed (default: stdout)");
  app.add_option("--newton-check", opt.newton_check_path, "CSV comparing the relaxation with minimize_newton");
  CLI11_PARSE(app, argc, argv);

  try {
    std::vector<std::string> overrides = opt.overrides;
    Scene base = load_scene(opt.scene_file.empty() ? std::nullopt
                                                   : std::optional<std::filesystem::path>(opt.scene_file),
                            overrides);
    if (base.initial.kind != InitialKind::two_spheres)
      throw InputError("initial.kind: this study needs two_spheres");
    if (base.bonds.mode != BondMode::breakable) throw InputError("bonds.mode: this study needs breakable");
    if (base.loading.model != LoadingModel::slab)
      throw InputError("loading.model: this study needs slab (no walls; the load is zero except in --newton-check)");
    const Variant variant = opt.variant == "frozen"    ? Variant::frozen
                            : opt.variant == "relaxed" ? Variant::relaxed
                                                       : Variant::rotations;

    auto open = [](const std::string& path) -> std::FILE* {
      if (path.empty()) return nullptr;
      std::FILE* f = std::fopen(path.c_str(), "w");
      if (!f) throw InputError("cannot write " + path);
      return f;
    };
    std::FILE* curve = open(opt.curve_path);
    std::FILE* check = open(opt.newton_check_path);
    std::FILE* summary = opt.summary_path.empty() ? stdout : open(opt.summary_path);
    if (curve) std::fprintf(curve, "seed,kind,d,bonds,force,energy,broken,created,longest,lateral,"
                          "rot0_x,rot0_y,rot0_z,rot1_x,rot1_y,rot1_z\n");
    if (check)
      std::fprintf(check, "seed,d,force,newton_d,energy,newton_energy,lateral,newton_lateral,"
                          "newton_termination,newton_certified,newton_iterations\n");
    std::fprintf(summary, "seed,variant,n_t,theta_min,l_o,l_a,fragility,l_max,bonds_contact,mean_length_contact,"
                          "force_contact,force_max,d_force_max,d_first_break,d_last_bond,broken,created,"
                          "dissipated,relax_failures,saddles,released_d_frozen,released_lateral_frozen,"
                          "released_energy_frozen,released_d,released_energy,released_certified,cpu_seconds\n");
    const Model m0 = Model::from_scene(base);
    for (int k = 0; k < opt.seeds; ++k) {
      Scene scene = base;
      scene.seed = static_cast<std::uint64_t>(opt.first_seed + k);
      const std::clock_t start = std::clock();
      Summary s = run_seed(scene, opt, variant, curve, check);
      s.seconds = double(std::clock() - start) / CLOCKS_PER_SEC;
      std::fprintf(summary, "%llu,%s,%d,%.6g,%.6g,%.6g,%.6g,%.12g,%d,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%d,%d,%.12g,%d,%d,%.12g,%.6g,%.12g,%.12g,%.12g,%d,%.4f\n",
                   static_cast<unsigned long long>(scene.seed), opt.variant.c_str(), scene.system.pins_per_sphere,
                   scene.system.theta_min, scene.bonds.rest_length, scene.bonds.creation_length,
                   scene.bonds.fragility, m0.l_max, s.bonds_contact, s.mean_length_contact, s.force_contact,
                   s.force_max, s.d_force_max, s.d_first_break, s.d_last_bond, s.totals.broken, s.totals.created,
                   s.totals.dissipated / m0.E_o, s.totals.relax_failures, s.totals.saddles, s.released_frozen.d,
                   s.released_frozen.lateral, s.released_frozen.energy, s.released_free.d, s.released_free.energy,
                   s.released_frozen.certified && s.released_free.certified ? 1 : 0, s.seconds);
      std::fflush(summary);
    }
    for (std::FILE* f : {curve, check}) if (f) std::fclose(f);
    if (summary != stdout) std::fclose(summary);
  } catch (const InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  return 0;
}
