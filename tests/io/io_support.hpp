#pragma once
// Shared by the io tests: a hand-built State with random contents (no dependence on the builders),
// a bit-level comparison of States, and a fixture that gives each test its own scratch directory.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <random>
#include <string>

#include "oedo/io/output_file.hpp"
#include "oedo/scene/errors.hpp"

namespace oedo::test {

inline std::uint64_t bits(double x) { return std::bit_cast<std::uint64_t>(x); }

/// N spheres with n_t pins each, random positions, orientations and pins, a few bonds and walls.
/// Some coordinates are -0.0 and a subnormal, which a lossy path would not keep.
inline State random_state(int n, int n_t, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, 11.0);
  std::normal_distribution<double> normal;
  State s;
  s.box.length = Eigen::Vector3d(11.0, 11.0, 0.0);
  for (int i = 0; i < n; ++i) {
    s.position.emplace_back(uniform(rng), uniform(rng), uniform(rng));
    s.orientation.push_back(
        Eigen::Quaterniond(normal(rng), normal(rng), normal(rng), normal(rng)).normalized());
    s.aggregate.push_back(i / 2);
  }
  s.position[0].x() = -0.0;
  if (n > 1) s.position[1].y() = 5e-324;
  s.pins_per_sphere = n_t;
  std::vector<Eigen::Vector3d> pins;
  for (int k = 0; k < n * n_t; ++k) pins.push_back(Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized());
  s.set_pins(std::move(pins));
  s.bonds = BondList(n, n_t);
  for (int i = 0; i + 1 < n; ++i) s.bonds.add({i, 1, i + 1, 0});
  if (n > 2 && n_t > 3) s.bonds.add({0, 3, n - 1, 2});
  s.has_walls = true;
  s.walls.bottom = -0.25;
  s.walls.top = uniform(rng) + 11.0;
  return s;
}

inline void expect_same_bits(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const char* what,
                             int index) {
  for (int c = 0; c < 3; ++c)
    EXPECT_EQ(bits(a[c]), bits(b[c])) << what << " " << index << " component " << c;
}

inline void expect_same_state(const State& a, const State& b) {
  ASSERT_EQ(a.size(), b.size());
  for (int i = 0; i < a.size(); ++i) {
    expect_same_bits(a.position[i], b.position[i], "position", i);
    const Eigen::Vector4d qa = a.orientation[i].coeffs(), qb = b.orientation[i].coeffs();
    for (int c = 0; c < 4; ++c) EXPECT_EQ(bits(qa[c]), bits(qb[c])) << "orientation " << i;
  }
  ASSERT_EQ(a.pins_per_sphere, b.pins_per_sphere);
  ASSERT_EQ(a.pins().size(), b.pins().size());
  for (std::size_t k = 0; k < a.pins().size(); ++k)
    expect_same_bits(a.pins()[k], b.pins()[k], "pin", static_cast<int>(k));
  EXPECT_EQ(a.aggregate, b.aggregate);
  EXPECT_EQ(a.slab, b.slab);
  EXPECT_EQ(a.bonds.bonds(), b.bonds.bonds());
  EXPECT_EQ(a.bonds.pins_per_sphere(), b.bonds.pins_per_sphere());
  for (const Bond& bond : b.bonds.bonds()) {
    EXPECT_FALSE(b.bonds.pin_free(bond.i, bond.p)) << "occupancy not rebuilt";
    EXPECT_FALSE(b.bonds.pin_free(bond.j, bond.q)) << "occupancy not rebuilt";
  }
  expect_same_bits(a.box.length, b.box.length, "box", 0);
  EXPECT_EQ(a.box.periodic_z, b.box.periodic_z);
  EXPECT_EQ(a.has_walls, b.has_walls);
  EXPECT_EQ(bits(a.walls.bottom), bits(b.walls.bottom));
  EXPECT_EQ(bits(a.walls.top), bits(b.walls.top));
}

inline RunHeader test_header() {
  RunHeader h;
  h.scene_toml = "seed = 7\n[system]\nN = 5\n# non-ASCII survives: \xc3\xa9\xce\xb4\n";
  h.seed = 7;
  return h;
}

/// Expects `body` to throw InputError whose message contains every string in `needles`.
inline void expect_input_error(const std::function<void()>& body,
                               const std::vector<std::string>& needles) {
  try {
    body();
    ADD_FAILURE() << "no InputError thrown";
  } catch (const InputError& e) {
    const std::string message = e.what();
    for (const std::string& needle : needles)
      EXPECT_NE(message.find(needle), std::string::npos)
          << "message '" << message << "' lacks '" << needle << "'";
  } catch (const std::exception& e) {
    ADD_FAILURE() << "threw another exception: " << e.what();
  }
}

class IoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::temp_directory_path() / ("oedo_io_" + std::to_string(::getpid()) + "_" +
                                                     info->test_suite_name() + "_" + info->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path file(const std::string& name) const { return dir_ / name; }
  /// The directory's entries, to prove nothing else (a partial file) was left behind.
  std::vector<std::string> entries() const {
    std::vector<std::string> names;
    for (const auto& entry : std::filesystem::directory_iterator(dir_))
      names.push_back(entry.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }
  std::filesystem::path dir_;
};

}  // namespace oedo::test
