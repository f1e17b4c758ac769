// validate_scene: each key's own range again (a Scene may be built in code), then the rules that
// tie keys together. Each rule throws InputError naming every key involved and its value. These
// are necessary conditions only: a builder may still fail (e.g. pins that do not fit).
#include <charconv>
#include <cmath>
#include <fstream>
#include <numbers>

#include "oedo/scene/parameters.hpp"
#include "oedo/scene/scene_io.hpp"

namespace oedo {

namespace {

constexpr double pi = std::numbers::pi;
constexpr double max_pressures = 1e6;  // a typo in ratio or step should not mean a run of years

[[noreturn]] void fail(const std::string& message) { throw InputError(message); }

std::string num(double x) { return format_number(x); }

// A derived quantity: 6 significant digits say enough, 17 would hide the point.
std::string approx(double x) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::general, 6);
  double rounded = x;
  std::from_chars(buf, res.ptr, rounded);
  return format_number(rounded);  // the shortest text of the rounded value: "1e8", not "1e+08"
}

std::string kv(std::string_view key, double x) { return std::string(key) + " = " + num(x); }

std::string message_value(const Parameter& p, const ParamValue& v) {
  if (const auto* d = std::get_if<double>(&v)) return format_number(*d);
  // A seed set in code above 2^63 - 1 travels as a negative int64; show what was set.
  if (p.type == ParamType::uint64)
    return std::to_string(static_cast<std::uint64_t>(std::get<std::int64_t>(v)));
  return format_value(v);
}

void check_single_keys(const Scene& scene) {
  for (const auto& p : scene_parameters()) {
    const ParamValue v = p.get(scene);
    if (const auto rule = p.check(v))
      fail(std::string(p.key) + " = " + message_value(p, v) + ": " + *rule);
  }
}

void check_bonds(const Scene& s) {
  const auto& b = s.bonds;
  if (b.mode == BondMode::breakable) {
    const double l_max = b.rest_length * (1.0 + std::sqrt(b.fragility));
    if (!(l_max > b.creation_length))
      fail(kv("bonds.l_a", b.creation_length) +
           ": must be below l_max = bonds.l_o (1 + sqrt(bonds.fragility)) = " + num(b.rest_length) +
           " (1 + sqrt(" + num(b.fragility) + ")) = " + approx(l_max) +
           " when bonds.mode = breakable: a bond created at l_a would break at once, forever");
  }
  if (b.mode != BondMode::none && s.system.pins_per_sphere < 1)
    fail("system.n_t = " + std::to_string(s.system.pins_per_sphere) +
         ": bonds need pins, n_t must be >= 1 unless bonds.mode = none");
  const int n_t = s.system.pins_per_sphere;
  if (n_t > 0) {
    // Each pin excludes a cap of half-angle theta_min/2 that no other pin's cap may overlap, and
    // random sequential addition jams when the caps cover 0.547 of the surface (the 2D RSA limit;
    // theta_min = 0.2 jams at about 218 pins).
    constexpr double kJamming = 0.547;
    const double coverage = n_t * (1.0 - std::cos(s.system.theta_min / 2.0)) / 2.0;
    if (coverage > kJamming)
      fail("system.n_t = " + std::to_string(n_t) + " pins with " +
           kv("system.theta_min", s.system.theta_min) +
           " rad cannot be placed by random sequential addition: their exclusion caps would cover " +
           approx(coverage) + " of the sphere, n_t (1 - cos(theta_min / 2)) / 2, above the jamming coverage " +
           approx(kJamming) + "; lower n_t or theta_min (theta_min <= " +
           approx(2.0 * std::acos(1.0 - 2.0 * kJamming / n_t)) + " for this n_t)");
  }
}

void check_box(const Scene& s) {
  // Two spheres may bond up to a centre distance 2a + l_a; the minimum image is unique for that
  // search only if every periodic length exceeds twice it.
  const double l_a = s.bonds.creation_length;
  const double min_length = 2.0 * (1.0 + l_a);
  const auto check_length = [&](std::string_view key, double L) {
    if (!(L > min_length))
      fail(kv(key, L) + ": must exceed 2 (2a + bonds.l_a) = 2 (1 + " + num(l_a) +
           ") = " + num(min_length) + " so that the periodic minimum image is unique");
  };
  check_length("box.Lx", s.box.Lx);
  check_length("box.Ly", s.box.Ly);
  if (s.loading.model != LoadingModel::bulk) return;
  if (s.box.Lz > 0.0) {
    check_length("box.Lz", s.box.Lz);
  } else if (s.initial.kind == InitialKind::random) {
    const double Lz = s.system.N * (pi / 6.0) / (s.initial.phi * s.box.Lx * s.box.Ly);
    if (!(Lz > min_length))
      fail("box.Lz = 0 is derived from system.N = " + std::to_string(s.system.N) + ", " +
           kv("initial.phi", s.initial.phi) + ", " + kv("box.Lx", s.box.Lx) + ", " +
           kv("box.Ly", s.box.Ly) + " as " + approx(Lz) +
           ", which must exceed 2 (1 + bonds.l_a) = " + approx(min_length) +
           "; raise system.N or lower initial.phi");
  }
}

void check_pressure(const Scene& s) {
  const auto& p = s.pressure;
  if (!(p.max >= p.first))
    fail(kv("pressure.P_max", p.max) + ": must be >= " + kv("pressure.P_1", p.first));
  double count = 0.0;
  std::string how;
  if (p.protocol == PressureProtocol::geometric) {
    count = std::floor(std::log(p.max / p.first) / std::log(p.ratio)) + 1.0;
    how = kv("pressure.ratio", p.ratio);
  } else {
    count = std::floor((p.max - p.first) / p.step) + 1.0;
    how = kv("pressure.step", p.step);
  }
  if (p.unload) count = 2.0 * count - 1.0;
  if (count > max_pressures)
    fail("pressure.protocol from " + kv("pressure.P_1", p.first) + " to " +
         kv("pressure.P_max", p.max) + " with " + how + " has " +
         (count < 1e18 ? std::to_string(static_cast<long long>(count)) : approx(count)) +
         " pressures, more than " + num(max_pressures));
}

void check_initial(const Scene& s) {
  const auto& in = s.initial;
  const int last = 3 * in.column_layers - 1;
  if (in.column_missing < -1 || in.column_missing > last)
    fail("initial.column_missing = " + std::to_string(in.column_missing) +
         ": must be -1 (none) or in [0, " + std::to_string(last) +
         "] for initial.column_layers = " + std::to_string(in.column_layers));

  if (in.kind == InitialKind::sediment && in.aggregate_size > s.system.N)
    fail("initial.N_a = " + std::to_string(in.aggregate_size) + " exceeds system.N = " +
         std::to_string(s.system.N) + ": a sediment needs at least one whole aggregate");

  if (in.kind == InitialKind::file) {
    if (in.file.empty()) fail("initial.file = \"\": initial.kind = file needs a file to read");
    std::ifstream probe(in.file);
    std::error_code ec;
    if (!std::filesystem::is_regular_file(in.file, ec) || !probe)
      fail("initial.file = " + format_value(ParamValue{in.file}) +
           ": not a readable file (initial.kind = file)");
  }

  if (s.loading.model == LoadingModel::bulk && in.kind != InitialKind::random &&
      in.kind != InitialKind::file)
    fail("loading.model = bulk needs initial.kind = random or file, not initial.kind = " +
         std::get<std::string>(find_parameter("initial.kind")->get(s)));

  if (in.kind == InitialKind::random && s.loading.model != LoadingModel::bulk) {
    // Between walls the random start fills a column of the height that gives initial.phi; it must
    // hold at least one sphere diameter.
    const double height = s.system.N * (pi / 6.0) / (s.initial.phi * s.box.Lx * s.box.Ly);
    if (!(height > 1.0))
      fail(kv("initial.phi", s.initial.phi) + " with system.N = " + std::to_string(s.system.N) + " in " +
           kv("box.Lx", s.box.Lx) + " x " + kv("box.Ly", s.box.Ly) + " gives a random start of height " +
           approx(height) + " [2a], less than one diameter: initial.phi must be below N pi / 6 / (Lx Ly) = " +
           approx(s.system.N * (pi / 6.0) / (s.box.Lx * s.box.Ly)) + " (or raise system.N, or shrink the box)");
  }

  if (in.kind == InitialKind::random && s.loading.model == LoadingModel::bulk && s.box.Lz > 0.0) {
    const double phi = s.system.N * (pi / 6.0) / (s.box.Lx * s.box.Ly * s.box.Lz);
    if (phi > 0.5)
      fail("system.N = " + std::to_string(s.system.N) + " spheres in " + kv("box.Lx", s.box.Lx) +
           ", " + kv("box.Ly", s.box.Ly) + ", " + kv("box.Lz", s.box.Lz) +
           " fill phi = " + approx(phi) +
           ": a random start needs phi <= 0.5 (set box.Lz = 0 to derive it from initial.phi)");
  }
}

void check_solver(const Scene& s) {
  // A key that one solver alone reads, set away from its default under another.
  auto only_for = [&](const char* key, SolverKind reader, const char* reader_word, const char* default_word) {
    const auto word = [&](const char* k) { return std::get<std::string>(find_parameter(k)->get(s)); };
    if (s.solver.kind != reader && word(key) != default_word)
      fail(std::string(key) + " = " + word(key) + ": only solver.kind = " + reader_word +
           " reads it, not solver.kind = " + word("solver.kind") + " (use " + key + " = " + default_word + ")");
  };
  // Newton's stop rule also weighs each dof's round-off floor, component by component; a mean
  // over spheres has no such floor, so only L-BFGS offers it.
  only_for("solver.residual_norm", SolverKind::lbfgs, "lbfgs", "max");
  only_for("solver.newton_linear", SolverKind::newton, "newton", "cholmod");
}

}  // namespace

void validate_scene(const Scene& scene) {
  check_single_keys(scene);
  check_bonds(scene);
  check_box(scene);
  check_pressure(scene);
  check_initial(scene);
  check_solver(scene);
}

}  // namespace oedo
