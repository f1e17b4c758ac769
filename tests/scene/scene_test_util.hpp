#pragma once
// Helpers shared by the scene tests: registry-driven scene comparison and, for every parameter,
// a valid value that differs from its default (awkward doubles, so round trips are really tested).
#include <gtest/gtest.h>

#include <string>
#include <variant>

#include "oedo/scene/parameters.hpp"

namespace oedo::test {

/// Compares two scenes key by key through the registry; doubles compare by their exact text, so
/// 0.0 and -0.0 or two neighbouring doubles differ.
inline void expect_same_scene(const Scene& a, const Scene& b) {
  for (const auto& p : scene_parameters()) {
    EXPECT_EQ(format_value(p.get(a)), format_value(p.get(b))) << p.key;
    EXPECT_TRUE(p.get(a) == p.get(b)) << p.key;
  }
}

/// A value allowed for `p` and different from `current`.
inline ParamValue alternate(const Parameter& p, const ParamValue& current) {
  switch (p.type) {
    case ParamType::integer:
    case ParamType::uint64: {
      const auto v = std::get<std::int64_t>(current);
      for (const std::int64_t c : {v + 1, v - 1, 2 * v, v + 3, std::int64_t{1}})
        if (c != v && !p.check(ParamValue{c})) return c;
      break;
    }
    case ParamType::real: {
      const double v = std::get<double>(current);
      for (const double c : {v + 1.0 / 3.0, v * (6.0 / 7.0), v / 3.0})
        if (c != v && !p.check(ParamValue{c})) return c;
      break;
    }
    case ParamType::boolean:
      return !std::get<bool>(current);
    case ParamType::string:
      return std::string("data dir/pos \"quoted\" \\ \xc3\xa9.txt");
    case ParamType::enumeration: {
      const auto& w = std::get<std::string>(current);
      for (std::size_t i = 0; i < p.words.size(); ++i)
        if (p.words[i] == w) return std::string(p.words[(i + 1) % p.words.size()]);
      break;
    }
  }
  ADD_FAILURE() << "no alternate value for " << p.key;
  return current;
}

/// Scene{} with every parameter set to its alternate value.
inline Scene changed_scene() {
  Scene s;
  for (const auto& p : scene_parameters()) p.set(s, alternate(p, p.get(s)));
  return s;
}

}  // namespace oedo::test
