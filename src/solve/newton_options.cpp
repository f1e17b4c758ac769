// Validation of NewtonOptions: every field's admissible range. On failure the message names the
// field, the value given and the bound it breaks, as the CLI prints it.
#include <fmt/format.h>

#include <cmath>

#include "oedo/solve/newton.hpp"

namespace oedo {

bool NewtonOptions::is_valid(std::string* message) const {
  auto fail = [&](const char* field, double value, const char* bound) {
    if (message) *message = fmt::format("NewtonOptions::{} = {:.6g} must be {}", field, value, bound);
    return false;
  };
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(tolerance)) return fail("tolerance", tolerance, "> 0");
  if (max_iterations < 0) return fail("max_iterations", max_iterations, ">= 0");
  if (factorization_threads < 0 || factorization_threads > 256)
    return fail("factorization_threads", factorization_threads, "in [0, 256] (0: CHOLMOD's)");
  if (!positive(min_shift)) return fail("min_shift", min_shift, "> 0");
  if (!positive(max_shift) || max_shift <= min_shift) return fail("max_shift", max_shift, "> min_shift");
  if (!positive(initial_shift) || initial_shift < min_shift || initial_shift > max_shift)
    return fail("initial_shift", initial_shift, "in [min_shift, max_shift]");
  if (!positive(indefinite_shift) || indefinite_shift > max_shift)
    return fail("indefinite_shift", indefinite_shift, "in (0, max_shift]");
  if (!positive(diagonal_floor)) return fail("diagonal_floor", diagonal_floor, "> 0");
  if (!(accept_ratio > 0.0 && accept_ratio < 0.25)) return fail("accept_ratio", accept_ratio, "in (0, 0.25)");
  if (!(roundoff_energy >= 0.0 && roundoff_energy < 1e-3))
    return fail("roundoff_energy", roundoff_energy, "in [0, 1e-3)");
  if (!positive(max_step)) return fail("max_step", max_step, "> 0");
  if (max_backtracks < 0) return fail("max_backtracks", max_backtracks, ">= 0");
  if (!(pattern_margin >= 0.0 && pattern_margin <= 1e3)) return fail("pattern_margin", pattern_margin, "in [0, 1e3]");
  if (ratio_backtracks < 0) return fail("ratio_backtracks", ratio_backtracks, ">= 0");
  if (!(certify_shift > 0.0 && certify_shift < 1.0)) return fail("certify_shift", certify_shift, "in (0, 1)");
  if (!(certify_floor > 0.0 && certify_floor <= 1.0)) return fail("certify_floor", certify_floor, "in (0, 1]");
  if (max_saddle_escapes < 0) return fail("max_saddle_escapes", max_saddle_escapes, ">= 0");
  if (!positive(escape_step)) return fail("escape_step", escape_step, "> 0");
  if (!(floor_factor >= 0.0 && floor_factor <= 1e6)) return fail("floor_factor", floor_factor, "in [0, 1e6]");
  if (noise_shifts < 0 || noise_shifts > 100) return fail("noise_shifts", noise_shifts, "in [0, 100]");
  if (!(noise_factor >= 1.0 && noise_factor <= 1e3)) return fail("noise_factor", noise_factor, "in [1, 1e3]");
  if (!(cg_forcing > 0.0 && cg_forcing < 1.0)) return fail("cg_forcing", cg_forcing, "in (0, 1)");
  if (cg_max_iterations < kMinimumCgCap) return fail("cg_max_iterations", cg_max_iterations, ">= kMinimumCgCap (10)");
  return true;
}

}  // namespace oedo
