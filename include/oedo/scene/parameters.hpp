#pragma once
// The registry of scene parameters: one row per TOML key, with its type, its binding to a Scene
// field, unit, meaning and single-key range. Parsing, overrides, validation and the TOML dump all
// walk this table, so a new parameter is one new row (plus a Scene field); defaults stay in
// Scene{}.
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "oedo/scene/scene.hpp"

namespace oedo {

enum class ParamType { integer, uint64, real, boolean, string, enumeration };

/// A value as it travels between TOML and the Scene. Integer kinds travel as int64 (TOML's own
/// integer type); enumerations travel as their word.
using ParamValue = std::variant<std::int64_t, double, bool, std::string>;

/// An interval of allowed numbers, optionally narrowed by a predicate (e.g. "a power of two").
/// The default admits every finite number; non-finite doubles are never admitted.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;
  bool (*extra)(double) = nullptr;
  std::string_view extra_rule = {};  ///< how `extra` reads in a message, e.g. "a power of two"

  bool contains(double x) const;
  /// "> 0", ">= 0", "in (0, 1]", "a power of two in [1, 1048576]": reads after "must be ".
  std::string describe() const;
};

/// Shorthands for the rows of the registry: range::above(0), range::closed(1, 1e7), ...
namespace range {
Range above(double lo);                   ///< (lo, inf)
Range at_least(double lo);                ///< [lo, inf)
Range closed(double lo, double hi);       ///< [lo, hi]
Range open(double lo, double hi);         ///< (lo, hi)
Range open_closed(double lo, double hi);  ///< (lo, hi]
Range closed_open(double lo, double hi);  ///< [lo, hi)
}  // namespace range

struct Parameter {
  std::string_view key;  ///< dotted TOML key, e.g. "bonds.l_o"
  ParamType type = ParamType::real;
  std::string_view unit;     ///< "2a", "E_o", "P_o", "rad", "1" (dimensionless), "" (none)
  std::string_view meaning;  ///< one line
  Range range;               ///< numeric types only
  std::vector<std::string_view> words;  ///< enumeration only, in the enum's declaration order
  std::function<ParamValue(const Scene&)> get;
  /// Stores a value that has already passed check(); the value's alternative matches `type`.
  std::function<void(Scene&, const ParamValue&)> set;

  /// Empty if allowed, else the rule it breaks, e.g. "must be > 0 (E_o)".
  std::optional<std::string> check(const ParamValue& value) const;
  /// The allowed values for documentation, e.g. "integer in [1, 10000000]", "one of a|b".
  std::string allowed() const;
  /// The part of the key before its first dot, "" for a top-level key.
  std::string_view section() const;
  /// The part of the key after its first dot (the whole key for a top-level key).
  std::string_view name() const;
};

/// Every parameter, in the order of the documented dump. Top-level keys first, then by section.
const std::vector<Parameter>& scene_parameters();

/// The row for a key, or nullptr.
const Parameter* find_parameter(std::string_view key);

/// The registry key closest to a misspelt one, if any is close enough to suggest.
std::optional<std::string_view> closest_key(std::string_view key);

/// Text of a value as TOML writes it: doubles in the shortest form that reads back exactly,
/// strings quoted and escaped.
std::string format_value(const ParamValue& value);

/// A double in the shortest form that reads back bit for bit, always with a '.' or exponent
/// so TOML reads it as a float ("10.0", "0.01", "1e-300").
std::string format_double(double x);

/// A double in the shortest exact form, for messages ("10", "0.5").
std::string format_number(double x);

}  // namespace oedo
