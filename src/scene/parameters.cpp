// The registry rows (one per scene key) and the helpers that check and print their values.
// Defaults are never written here: they are read from Scene{} through each row's binding.
// To add a parameter: add a Scene field, then one row below in the section it belongs to.
#include "oedo/scene/parameters.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numbers>
#include <type_traits>
#include <utility>

namespace oedo {

std::string format_number(double x) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, x);
  std::string s(buf, res.ptr);
  // "1e+06" -> "1e6", "1e-05" -> "1e-5": same value, as a person writes it.
  if (const auto e = s.find('e'); e != std::string::npos) {
    std::string exponent = s.substr(e + 1);
    const bool negative = exponent.starts_with('-');
    if (negative || exponent.starts_with('+')) exponent.erase(0, 1);
    exponent.erase(0, std::min(exponent.find_first_not_of('0'), exponent.size() - 1));
    s = s.substr(0, e + 1) + (negative ? "-" : "") + exponent;
  }
  return s;
}

std::string format_double(double x) {
  std::string s = format_number(x);
  // "10" would read back as a TOML integer; "inf" and "nan" are TOML floats already.
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

namespace {

std::string toml_quote(std::string_view s) {
  std::string out = "\"";
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (u < 0x20 || u == 0x7f) {
          static constexpr char hex[] = "0123456789ABCDEF";
          out += "\\u00";
          out += hex[u >> 4];
          out += hex[u & 0xf];
        } else {
          out += c;  // UTF-8 passes through: TOML strings are UTF-8
        }
    }
  }
  return out + "\"";
}

std::string format_bound(double x, bool integral) {
  // 2^63 as a double stands for the largest TOML (signed 64-bit) integer.
  if (integral && x >= 0x1p63) return std::to_string(std::numeric_limits<std::int64_t>::max());
  if (integral && std::isfinite(x)) return std::to_string(static_cast<long long>(x));
  return format_number(x);
}

std::string join_words(const std::vector<std::string_view>& words) {
  std::string out;
  for (const auto w : words) {
    if (!out.empty()) out += '|';
    out += w;
  }
  return out;
}

std::string unit_suffix(std::string_view unit) {
  if (unit.empty() || unit == "1") return {};
  return " (" + std::string(unit) + ")";
}

bool power_of_two(double x) {
  if (x < 1.0 || x != std::floor(x)) return false;
  const auto n = static_cast<std::uint64_t>(x);
  return (n & (n - 1)) == 0;
}

std::string describe_range(const Range& r, bool integral) {
  const bool has_lo = std::isfinite(r.lo);
  const bool has_hi = std::isfinite(r.hi);
  std::string s;
  if (has_lo && has_hi) {
    s = std::string("in ") + (r.lo_open ? "(" : "[") + format_bound(r.lo, integral) + ", " +
        format_bound(r.hi, integral) + (r.hi_open ? ")" : "]");
  } else if (has_lo) {
    s = std::string(r.lo_open ? "> " : ">= ") + format_bound(r.lo, integral);
  } else if (has_hi) {
    s = std::string(r.hi_open ? "< " : "<= ") + format_bound(r.hi, integral);
  } else {
    s = "finite";
  }
  if (r.extra != nullptr) s = std::string(r.extra_rule) + " " + s;
  return s;
}

// --- Row factories. A field is a generic lambda `[](auto& s) -> auto& { return s.a.b; }` so the
// same binding serves the const getter and the setter.

template <class Field>
Parameter number(std::string_view key, Field field, std::string_view unit, std::string_view meaning,
                 Range range) {
  using T = std::remove_cvref_t<decltype(field(std::declval<Scene&>()))>;
  Parameter p;
  p.key = key;
  p.unit = unit;
  p.meaning = meaning;
  p.range = range;
  if constexpr (std::is_same_v<T, double>) {
    p.type = ParamType::real;
    p.get = [field](const Scene& s) { return ParamValue{field(s)}; };
    p.set = [field](Scene& s, const ParamValue& v) { field(s) = std::get<double>(v); };
  } else if constexpr (std::is_same_v<T, int>) {
    p.type = ParamType::integer;
    p.get = [field](const Scene& s) { return ParamValue{std::int64_t{field(s)}}; };
    p.set = [field](Scene& s, const ParamValue& v) {
      field(s) = static_cast<int>(std::get<std::int64_t>(v));
    };
  } else if constexpr (std::is_same_v<T, std::uint64_t>) {
    p.type = ParamType::uint64;
    p.get = [field](const Scene& s) { return ParamValue{static_cast<std::int64_t>(field(s))}; };
    p.set = [field](Scene& s, const ParamValue& v) {
      field(s) = static_cast<std::uint64_t>(std::get<std::int64_t>(v));
    };
  } else {
    static_assert(std::is_same_v<T, double>, "number(): field must be double, int or uint64_t");
  }
  return p;
}

template <class Field>
Parameter flag(std::string_view key, Field field, std::string_view meaning) {
  Parameter p;
  p.key = key;
  p.type = ParamType::boolean;
  p.unit = "";
  p.meaning = meaning;
  p.get = [field](const Scene& s) { return ParamValue{field(s)}; };
  p.set = [field](Scene& s, const ParamValue& v) { field(s) = std::get<bool>(v); };
  return p;
}

template <class Field>
Parameter text(std::string_view key, Field field, std::string_view meaning) {
  Parameter p;
  p.key = key;
  p.type = ParamType::string;
  p.unit = "";
  p.meaning = meaning;
  p.get = [field](const Scene& s) { return ParamValue{field(s)}; };
  p.set = [field](Scene& s, const ParamValue& v) { field(s) = std::get<std::string>(v); };
  return p;
}

/// `words` name the enum's values in declaration order (word i <-> static_cast<E>(i)).
template <class Field>
Parameter choice(std::string_view key, Field field, std::vector<std::string_view> words,
                 std::string_view meaning) {
  using E = std::remove_cvref_t<decltype(field(std::declval<Scene&>()))>;
  static_assert(std::is_enum_v<E>, "choice(): field must be an enum");
  Parameter p;
  p.key = key;
  p.type = ParamType::enumeration;
  p.unit = "";
  p.meaning = meaning;
  p.words = words;
  p.get = [field, words](const Scene& s) {
    const auto i = static_cast<std::size_t>(field(s));
    return ParamValue{std::string(i < words.size() ? words[i] : "?")};
  };
  p.set = [field, words](Scene& s, const ParamValue& v) {
    const auto& w = std::get<std::string>(v);
    const auto it = std::find(words.begin(), words.end(), w);
    field(s) = static_cast<E>(it - words.begin());
  };
  return p;
}

std::vector<Parameter> make_registry() {
  using namespace range;
  constexpr double pi = std::numbers::pi;
  Range pow2 = closed(1, 1 << 20);
  pow2.extra = power_of_two;
  pow2.extra_rule = "a power of two";

  std::vector<Parameter> r;
  // Top-level keys come first: TOML cannot place a bare key after a table header.
  r.push_back(number(
      "seed", [](auto& s) -> auto& { return s.seed; }, "1",
      "random seed of pins, aggregates and placements; a run repeats bit for bit",
      closed(0, 0x1p63)));  // TOML integers are signed 64-bit

  r.push_back(number(
      "system.N", [](auto& s) -> auto& { return s.system.N; }, "1",
      "number of spheres (sediment, random); lattices and files fix their own", closed(1, 1e7)));
  r.push_back(number(
      "system.n_t", [](auto& s) -> auto& { return s.system.pins_per_sphere; }, "1",
      "pins per sphere n_t, placed by random sequential addition", closed(0, 1e5)));
  r.push_back(number(
      "system.theta_min", [](auto& s) -> auto& { return s.system.theta_min; }, "rad",
      "smallest angle between two pins of one sphere", open(0, pi)));

  r.push_back(number(
      "box.Lx", [](auto& s) -> auto& { return s.box.Lx; }, "2a", "periodic box length along x",
      open_closed(0, 1e6)));
  r.push_back(number(
      "box.Ly", [](auto& s) -> auto& { return s.box.Ly; }, "2a", "periodic box length along y",
      open_closed(0, 1e6)));
  r.push_back(number(
      "box.Lz", [](auto& s) -> auto& { return s.box.Lz; }, "2a",
      "bulk only: periodic box height; 0 = from system.N and initial.phi", closed(0, 1e6)));

  r.push_back(choice(
      "bonds.mode", [](auto& s) -> auto& { return s.bonds.mode; },
      {"none", "permanent", "breakable"},
      "none: frictionless; permanent: made once, never broken; breakable: made "
      "and broken at every pass"));
  r.push_back(number(
      "bonds.l_o", [](auto& s) -> auto& { return s.bonds.rest_length; }, "2a",
      "spring rest length l_o; E_o = k l_o^2 / 2, P_o = k l_o / (pi a^2)", open_closed(0, 1)));
  r.push_back(number(
      "bonds.l_a", [](auto& s) -> auto& { return s.bonds.creation_length; }, "2a",
      "creation distance l_a: two free pins closer than l_a bond", open_closed(0, 1)));
  r.push_back(number(
      "bonds.fragility", [](auto& s) -> auto& { return s.bonds.fragility; }, "E_d/E_o",
      "bond breaking energy; l_max = l_o (1 + sqrt(E_d/E_o))", open_closed(0, 1e8)));
  r.push_back(choice(
      "bonds.breaking", [](auto& s) -> auto& { return s.bonds.breaking; },
      {"all", "most_stretched"},
      "per bond pass: break every bond over l_max, or only the most stretched"));

  r.push_back(number(
      "core.c_core", [](auto& s) -> auto& { return s.core.c_core; }, "1",
      "core stiffness factor: k_c = c_core E_d / a^2", open_closed(0, 1e6)));
  r.push_back(number(
      "core.k_c", [](auto& s) -> auto& { return s.core.stiffness; }, "k",
      "absolute core stiffness k_c; 0 = derive from core.c_core", closed(0, 1e12)));
  r.push_back(flag(
      "core.hard_limit", [](auto& s) -> auto& { return s.core.hard_limit; },
      "overlap may never exceed a/10 (kept as a constraint)"));
  r.push_back(number(
      "core.barrier_onset", [](auto& s) -> auto& { return s.core.barrier_onset; }, "1",
      "hard-limit barrier acts for overlap > barrier_onset * a/10", closed_open(0, 1)));

  r.push_back(choice(
      "loading.model", [](auto& s) -> auto& { return s.loading.model; }, {"slab", "piston", "bulk"},
      "slab: the paper's pressure slabs; piston: two rigid walls; bulk: periodic "
      "box"));
  r.push_back(choice(
      "loading.box", [](auto& s) -> auto& { return s.loading.box; }, {"fixed", "iso", "z"},
      "bulk only: box degrees of freedom: none, isotropic scale, or L_z alone"));

  r.push_back(choice(
      "pressure.protocol", [](auto& s) -> auto& { return s.pressure.protocol; },
      {"geometric", "linear"}, "P_k = P_1 ratio^k, or P_k = P_1 + k step, up to P_max"));
  r.push_back(number(
      "pressure.P_1", [](auto& s) -> auto& { return s.pressure.first; }, "P_o", "first pressure",
      open_closed(0, 1e12)));
  r.push_back(number(
      "pressure.ratio", [](auto& s) -> auto& { return s.pressure.ratio; }, "1",
      "geometric protocol: ratio of successive pressures", open_closed(1, 1e6)));
  r.push_back(number(
      "pressure.step", [](auto& s) -> auto& { return s.pressure.step; }, "P_o",
      "linear protocol: pressure increment", open_closed(0, 1e12)));
  r.push_back(number(
      "pressure.P_max", [](auto& s) -> auto& { return s.pressure.max; }, "P_o",
      "last pressure: no P_k above it", open_closed(0, 1e12)));
  r.push_back(flag(
      "pressure.unload", [](auto& s) -> auto& { return s.pressure.unload; },
      "after P_max, step back down through the same pressures to P_1 (a loading-unloading cycle)"));

  r.push_back(choice(
      "initial.kind", [](auto& s) -> auto& { return s.initial.kind; },
      {"sediment", "random", "two_spheres", "tetrahedron", "column", "file"},
      "initial state: aggregate sediment, random gas, a lattice, or a file"));
  r.push_back(number(
      "initial.N_a", [](auto& s) -> auto& { return s.initial.aggregate_size; }, "1",
      "sediment: particles per aggregate (hierarchical, equal halves)", pow2));
  r.push_back(number(
      "initial.g_c", [](auto& s) -> auto& { return s.initial.contact_gap; }, "2a",
      "sediment: aggregate neighbours sit at centre distance 2a + g_c", closed_open(0, 1)));
  r.push_back(number(
      "initial.phi", [](auto& s) -> auto& { return s.initial.phi; }, "1",
      "random: volume fraction of the random start", open_closed(0, 0.5)));
  r.push_back(number(
      "initial.column_layers", [](auto& s) -> auto& { return s.initial.column_layers; }, "1",
      "column: layers of the triangular column, 3 spheres each", closed(1, 1e4)));
  r.push_back(number(
      "initial.column_missing", [](auto& s) -> auto& { return s.initial.column_missing; }, "1",
      "column: index of a removed sphere, -1 = none", closed(-1, 3e4 - 1)));
  r.push_back(text(
      "initial.file", [](auto& s) -> auto& { return s.initial.file; },
      "file: positions (and orientations) to load; relative to the scene file"));

  r.push_back(choice(
      "solver.kind", [](auto& s) -> auto& { return s.solver.kind; }, {"explicit", "lbfgs", "newton"},
      "equilibrium solver: the paper's explicit stepper, L-BFGS, or sparse Newton (CHOLMOD)"));
  r.push_back(number(
      "solver.tolerance", [](auto& s) -> auto& { return s.solver.tolerance; }, "1",
      "implicit solvers stop when the largest residual force <= tolerance * pi a^2 P (lbfgs with "
      "solver.residual_norm = rms: their root mean square)",
      closed(1e-15, 1)));
  r.push_back(choice(
      "solver.residual_norm", [](auto& s) -> auto& { return s.solver.residual_norm; }, {"max", "rms"},
      "lbfgs: what solver.tolerance bounds: the largest sphere's residual force and torque, or their root mean "
      "square over spheres (|F|_2 / sqrt(N), the 2-norm other codes stop on); walls and box by their largest"));
  r.push_back(number(
      "solver.max_iterations", [](auto& s) -> auto& { return s.solver.max_iterations; }, "1",
      "newton: iterations per minimization", closed(1, 1e9)));
  r.push_back(number(
      "solver.max_evaluations", [](auto& s) -> auto& { return s.solver.max_evaluations; }, "1",
      "lbfgs: energy evaluations per minimization", closed(1, 1e9)));
  r.push_back(number(
      "solver.lbfgs_memory", [](auto& s) -> auto& { return s.solver.lbfgs_memory; }, "1",
      "lbfgs (and Newton's L-BFGS approach): correction pairs kept", closed(1, 1000)));
  r.push_back(choice(
      "solver.lbfgs_library", [](auto& s) -> auto& { return s.solver.lbfgs_library; }, {"lbfgspp", "nlopt", "oedo"},
      "lbfgs: what drives it: oedo (its own driver, LBFGSpp's algorithm computed on dot products of the stored "
      "pairs), LBFGSpp or NLopt (Luksan's PLIS)"));
  r.push_back(number(
      "solver.lbfgs_precondition_every", [](auto& s) -> auto& { return s.solver.lbfgs_precondition_every; }, "1",
      "lbfgs: 0 = no preconditioner; n = L-BFGS preconditioned by the Hessian of a run's start, refactorized "
      "every n iterations (dearer than it saves on dense packings)",
      closed(0, 1e9)));
  r.push_back(number(
      "solver.max_passes", [](auto& s) -> auto& { return s.solver.max_passes; }, "1",
      "implicit solvers: minimize + bond pass cycles per pressure before giving up", closed(1, 1e9)));
  r.push_back(number(
      "solver.threads", [](auto& s) -> auto& { return s.solver.threads; }, "1",
      "implicit solvers: threads evaluating the bond and core terms (a run repeats bit for bit for a given count, "
      "not across counts)",
      closed(1, 256)));
  r.push_back(number(
      "solver.lbfgs_approach", [](auto& s) -> auto& { return s.solver.lbfgs_approach; }, "1",
      "newton: first L-BFGS down to this relative residual, then Newton to solver.tolerance (0 = Newton "
      "throughout), in minimizations that start above solver.lbfgs_approach_from",
      closed(0, 1)));
  r.push_back(number(
      "solver.lbfgs_approach_from", [](auto& s) -> auto& { return s.solver.lbfgs_approach_from; }, "1",
      "newton: the L-BFGS approach runs only where a minimization starts above this relative residual (a fresh "
      "sediment's collapse starts at 1e3-4e3, a settled state under the next pressure at 0.2-30; 0 = always)",
      closed(0, 1e300)));
  r.push_back(number(
      "solver.lbfgs_approach_budget", [](auto& s) -> auto& { return s.solver.lbfgs_approach_budget; }, "1",
      "newton: L-BFGS evaluations per degree of freedom the approach may spend before Newton takes over",
      closed(0.01, 1e6)));
  r.push_back(number(
      "solver.lbfgs_approach_precondition_every", [](auto& s) -> auto& {
        return s.solver.lbfgs_approach_precondition_every;
      }, "1",
      "newton: the L-BFGS approach preconditioned by the Hessian of a run's start, refactorized every this many "
      "iterations (0 = not preconditioned)",
      closed(0, 1e9)));
  r.push_back(choice(
      "solver.lbfgs_approach_library", [](auto& s) -> auto& { return s.solver.lbfgs_approach_library; },
      {"lbfgspp", "nlopt", "oedo"}, "newton: the library that drives the L-BFGS approach (as solver.lbfgs_library)"));
  r.push_back(flag(
      "solver.lbfgs_approach_after_bond_pass", [](auto& s) -> auto& { return s.solver.lbfgs_approach_after_bond_pass; },
      "newton: the L-BFGS approach also in a pressure's later passes, which start from an equilibrium plus the "
      "bonds one pass changed (false: Newton alone there; at low loads their relative residual can pass "
      "solver.lbfgs_approach_from after a few new bonds)"));
  r.push_back(number(
      "solver.newton_patience", [](auto& s) -> auto& { return s.solver.newton_patience; }, "1",
      "newton: in a pressure's first pass, Newton iterations still above solver.lbfgs_approach after which "
      "L-BFGS takes over down to it, then Newton again, in turn, unless the hard-limit barrier already makes the "
      "packing 1e4 times stiffer than its springs (0 = Newton alone; faster rearrangements, but another "
      "minimizer's path picks other minima: bench/README.md, session 19)",
      closed(0, 1e9)));
  r.push_back(number(
      "solver.lbfgs_takeover_budget", [](auto& s) -> auto& { return s.solver.lbfgs_takeover_budget; }, "1",
      "newton: L-BFGS evaluations per degree of freedom each take-over after solver.newton_patience may spend",
      closed(0.01, 1e6)));
  r.push_back(flag(
      "solver.barrier_duals", [](auto& s) -> auto& { return s.solver.barrier_duals; },
      "newton: each contact in the hard-limit barrier learns the force it will bear, so that steps land short "
      "of the limit (the minimum is the same; false = the paths of builds before session 8)"));
  r.push_back(choice(
      "solver.newton_linear", [](auto& s) -> auto& { return s.solver.newton_linear; }, {"cholmod", "cg", "auto"},
      "newton: each step's shifted system by a sparse Cholesky factorization (CHOLMOD), by Jacobi-"
      "preconditioned conjugate gradients (inexact steps, cost about linear in N), or by conjugate gradients "
      "until one solve costs about a factorization, then by factorizations for the rest of the minimization"));
  r.push_back(number(
      "solver.explicit_alpha_max", [](auto& s) -> auto& { return s.solver.explicit_alpha_max; }, "1/k",
      "explicit: stability cap on the step coefficient alpha; 0 = from the stiffest spring", closed(0, 1e6)));
  r.push_back(number(
      "solver.explicit_move_cap", [](auto& s) -> auto& { return s.solver.explicit_move_cap; }, "2a",
      "explicit: largest translation per step (paper: a/10)", open_closed(0, 1)));
  r.push_back(number(
      "solver.explicit_stop_displacement", [](auto& s) -> auto& { return s.solver.explicit_stop_displacement; },
      "2a", "explicit: stop when max and mean displacement stay below this (paper: a/100)", open_closed(0, 1)));
  r.push_back(number(
      "solver.explicit_stop_steps", [](auto& s) -> auto& { return s.solver.explicit_stop_steps; }, "1",
      "explicit: ... for this many consecutive steps (paper: 20)", closed(1, 1e9)));
  r.push_back(number(
      "solver.explicit_max_steps", [](auto& s) -> auto& { return s.solver.explicit_max_steps; }, "1",
      "explicit: steps per pressure before giving up", closed(1, 1e9)));
  return r;
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

std::string_view leaf(std::string_view key) {
  const auto dot = key.rfind('.');
  return dot == std::string_view::npos ? key : key.substr(dot + 1);
}

}  // namespace

namespace range {
Range above(double lo) { return Range{.lo = lo, .lo_open = true}; }
Range at_least(double lo) { return Range{.lo = lo}; }
Range closed(double lo, double hi) { return Range{.lo = lo, .hi = hi}; }
Range open(double lo, double hi) {
  return Range{.lo = lo, .hi = hi, .lo_open = true, .hi_open = true};
}
Range open_closed(double lo, double hi) { return Range{.lo = lo, .hi = hi, .lo_open = true}; }
Range closed_open(double lo, double hi) { return Range{.lo = lo, .hi = hi, .hi_open = true}; }
}  // namespace range

bool Range::contains(double x) const {
  if (!std::isfinite(x)) return false;
  if (lo_open ? !(x > lo) : !(x >= lo)) return false;
  if (hi_open ? !(x < hi) : !(x <= hi)) return false;
  return extra == nullptr || extra(x);
}

std::string Range::describe() const { return describe_range(*this, false); }

std::optional<std::string> Parameter::check(const ParamValue& value) const {
  switch (type) {
    case ParamType::integer:
    case ParamType::uint64: {
      const auto* v = std::get_if<std::int64_t>(&value);
      if (v == nullptr) return "expected an integer";
      if (!range.contains(static_cast<double>(*v)))
        return "must be " + describe_range(range, true) + unit_suffix(unit);
      return std::nullopt;
    }
    case ParamType::real: {
      const auto* v = std::get_if<double>(&value);
      if (v == nullptr) return "expected a number";
      if (!range.contains(*v)) return "must be " + describe_range(range, false) + unit_suffix(unit);
      return std::nullopt;
    }
    case ParamType::boolean:
      if (!std::holds_alternative<bool>(value)) return "expected true or false";
      return std::nullopt;
    case ParamType::string:
      if (!std::holds_alternative<std::string>(value)) return "expected a string";
      return std::nullopt;
    case ParamType::enumeration: {
      const auto* v = std::get_if<std::string>(&value);
      if (v == nullptr || std::find(words.begin(), words.end(), *v) == words.end())
        return "must be one of " + join_words(words);
      return std::nullopt;
    }
  }
  return "unknown parameter type";
}

std::string Parameter::allowed() const {
  switch (type) {
    case ParamType::integer:
    case ParamType::uint64:
      return (range.extra ? "integer, " : "integer ") + describe_range(range, true);
    case ParamType::real:
      return (range.extra ? "number, " : "number ") + describe_range(range, false);
    case ParamType::boolean:
      return "true or false";
    case ParamType::string:
      return "string";
    case ParamType::enumeration:
      return "one of " + join_words(words);
  }
  return {};
}

std::string_view Parameter::section() const {
  const auto dot = key.find('.');
  return dot == std::string_view::npos ? std::string_view{} : key.substr(0, dot);
}

std::string_view Parameter::name() const {
  const auto dot = key.find('.');
  return dot == std::string_view::npos ? key : key.substr(dot + 1);
}

const std::vector<Parameter>& scene_parameters() {
  static const std::vector<Parameter> registry = make_registry();
  return registry;
}

const Parameter* find_parameter(std::string_view key) {
  for (const auto& p : scene_parameters())
    if (p.key == key) return &p;
  return nullptr;
}

std::optional<std::string_view> closest_key(std::string_view key) {
  std::optional<std::string_view> best;
  std::size_t best_score = std::string_view::npos;
  for (const auto& p : scene_parameters()) {
    std::size_t score = edit_distance(key, p.key);
    // The right name in the wrong section ("system.l_o", or "l_o" at top level) is a near miss.
    if (leaf(key) == leaf(p.key)) score = std::min<std::size_t>(score, 1);
    if (score < best_score) {
      best_score = score;
      best = p.key;
    }
  }
  if (best && best_score <= std::max<std::size_t>(2, best->size() / 4)) return best;
  return std::nullopt;
}

std::string format_value(const ParamValue& value) {
  return std::visit(
      [](const auto& v) -> std::string {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, std::int64_t>)
          return std::to_string(v);
        else if constexpr (std::is_same_v<T, double>)
          return format_double(v);
        else if constexpr (std::is_same_v<T, bool>)
          return v ? "true" : "false";
        else
          return toml_quote(v);
      },
      value);
}

}  // namespace oedo
