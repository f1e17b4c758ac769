#pragma once
// Random streams for the initial states. Each part (pins, aggregates, deposition, ...) draws from
// its own substream of the scene seed, so changing one part never shifts the numbers of another.
// Every draw is built from the raw 64-bit engine output with exact arithmetic and sqrt only, so a
// seed gives the same numbers with any standard library (no std::*_distribution, no libm trig).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <random>

namespace oedo {

using Rng = std::mt19937_64;

/// Substream numbers used by build_initial_state; one per independent part of the start.
enum class RngStream : std::uint64_t { pins = 1, aggregates = 2, deposition = 3, packing = 4 };

/// An engine seeded from (seed, stream) through std::seed_seq, whose algorithm the standard fixes.
Rng make_stream(std::uint64_t seed, std::uint64_t stream);
inline Rng make_stream(std::uint64_t seed, RngStream stream) {
  return make_stream(seed, static_cast<std::uint64_t>(stream));
}

/// Uniform on [0, 1) with 53 random bits.
inline double uniform01(Rng& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

/// Uniform on [lo, hi).
inline double uniform(Rng& rng, double lo, double hi) { return lo + (hi - lo) * uniform01(rng); }

/// Uniform integer in [0, n), n >= 1, without modulo bias.
std::uint64_t uniform_index(Rng& rng, std::uint64_t n);

/// Uniform on the unit sphere (Marsaglia 1972).
Eigen::Vector3d random_unit_vector(Rng& rng);

/// Uniform on SO(3): a uniform unit quaternion (Marsaglia's 4-d method).
Eigen::Quaterniond random_rotation(Rng& rng);

}  // namespace oedo
