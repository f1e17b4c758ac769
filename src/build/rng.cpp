// Substreams and the few distributions the builders need, built from raw engine bits with exact
// arithmetic and sqrt only, so a seed means the same numbers with any standard library.
#include "oedo/build/rng.hpp"

#include <array>
#include <cmath>

namespace oedo {

Rng make_stream(std::uint64_t seed, std::uint64_t stream) {
  // seed_seq mixes 32-bit words; feeding all four halves keeps distinct (seed, stream) distinct.
  std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                    static_cast<std::uint32_t>(stream), static_cast<std::uint32_t>(stream >> 32)};
  return Rng(seq);
}

std::uint64_t uniform_index(Rng& rng, std::uint64_t n) {
  // Reject the top partial block of 2^64 so every residue is equally likely.
  const std::uint64_t limit = std::uint64_t(-1) - (std::uint64_t(-1) % n + 1) % n;
  std::uint64_t r;
  do r = rng();
  while (r > limit);
  return r % n;
}

namespace {
// A point uniform in the unit disc, by rejection from the square, with s = x^2 + y^2.
std::array<double, 3> unit_disc(Rng& rng) {
  for (;;) {
    const double x = 2.0 * uniform01(rng) - 1.0;
    const double y = 2.0 * uniform01(rng) - 1.0;
    const double s = x * x + y * y;
    if (s < 1.0) return {x, y, s};
  }
}
}  // namespace

Eigen::Vector3d random_unit_vector(Rng& rng) {
  const auto [x, y, s] = unit_disc(rng);
  const double f = 2.0 * std::sqrt(1.0 - s);
  return {f * x, f * y, 1.0 - 2.0 * s};
}

Eigen::Quaterniond random_rotation(Rng& rng) {
  const auto [x1, x2, s1] = unit_disc(rng);
  std::array<double, 3> second;
  do second = unit_disc(rng);
  while (second[2] == 0.0);  // s2 divides below
  const auto [x3, x4, s2] = second;
  const double f = std::sqrt((1.0 - s1) / s2);
  Eigen::Quaterniond q(x1, x2, f * x3, f * x4);
  q.normalize();  // already unit up to rounding; make it exact to the last bit or two
  return q;
}

}  // namespace oedo
