// build_initial_state: box, pins, walls, aggregates and the first bond pass for each kind;
// reproducible from the seed, with independent streams.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <numbers>

#include "build_test_util.hpp"
#include "oedo/build/initial_state.hpp"
#include "oedo/scene/errors.hpp"

namespace oedo {
namespace {

State build(const Scene& scene) { return build_initial_state(scene, Model::from_scene(scene)); }

std::pair<double, double> z_range(const State& s) {
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& p : s.position) {
    lo = std::min(lo, p.z());
    hi = std::max(hi, p.z());
  }
  return {lo, hi};
}

TEST(InitialState, FrictionlessSpheresCarryNoPins) {
  Scene scene;
  scene.bonds.mode = BondMode::none;
  const State s = build(scene);
  EXPECT_EQ(s.pins_per_sphere, 0);
  EXPECT_TRUE(s.pins().empty());
  EXPECT_EQ(s.bonds.size(), 0);
}

TEST(InitialState, DefaultSediment) {
  const Scene scene;
  const State s = build(scene);
  ASSERT_EQ(s.size(), scene.system.N);
  EXPECT_EQ(s.orientation.size(), s.position.size());
  EXPECT_EQ(s.aggregate.size(), s.position.size());
  EXPECT_EQ(s.pins_per_sphere, scene.system.pins_per_sphere);
  ASSERT_EQ(s.pins().size(), static_cast<std::size_t>(s.size()) * scene.system.pins_per_sphere);
  for (const auto& u : s.pins()) ASSERT_NEAR(u.norm(), 1.0, 1e-14);
  EXPECT_FALSE(s.box.periodic_z);
  EXPECT_EQ(s.box.length.x(), scene.box.Lx);
  EXPECT_EQ(s.box.length.y(), scene.box.Ly);
  EXPECT_GE(testing::min_pair_distance(s.position, s.box), 1.0 - 1e-9);
  const auto [lo, hi] = z_range(s);
  ASSERT_TRUE(s.has_walls);  // piston is the default loading
  EXPECT_DOUBLE_EQ(s.walls.bottom, lo - 0.5);
  EXPECT_DOUBLE_EQ(s.walls.top, hi + 0.5);
  EXPECT_TRUE(s.slab.empty());
  // Aggregates touch inside and rest on one another: the first pass must tie them.
  EXPECT_GT(s.bonds.size(), 10 * s.size());
  for (const auto& q : s.orientation) EXPECT_EQ(q.coeffs(), Eigen::Quaterniond::Identity().coeffs());
}

TEST(InitialState, SameSeedSameStateOtherSeedDiffers) {
  Scene scene;
  scene.system.N = 120;
  const State a = build(scene), b = build(scene);
  EXPECT_EQ(a.position, b.position);
  EXPECT_EQ(a.pins(), b.pins());
  EXPECT_EQ(a.aggregate, b.aggregate);
  EXPECT_EQ(a.bonds.bonds(), b.bonds.bonds());
  scene.seed = 2;
  const State c = build(scene);
  EXPECT_NE(a.position, c.position);
  EXPECT_NE(a.pins(), c.pins());
}

TEST(InitialState, PinsDoNotShiftPositions) {
  Scene scene;
  scene.system.N = 120;
  const State a = build(scene);
  scene.system.pins_per_sphere = 80;
  scene.system.theta_min = 0.3;
  const State b = build(scene);
  EXPECT_EQ(a.position, b.position);
  EXPECT_NE(a.pins().size(), b.pins().size());
}

TEST(InitialState, NoBondsInModeNone) {
  Scene scene;
  scene.system.N = 64;
  scene.bonds.mode = BondMode::none;
  EXPECT_EQ(build(scene).bonds.size(), 0);
}

// Two touching spheres share about n_t l_a / 4a = 50 bonds (MODEL.md, Bonds): a check of the
// pins and the pass together. The count is random; 50 +- 20 is several sd.
TEST(InitialState, TwoSpheresShareAboutFiftyBonds) {
  Scene scene;
  scene.initial.kind = InitialKind::two_spheres;
  scene.bonds.mode = BondMode::permanent;
  double total = 0.0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    scene.seed = seed;
    const State s = build(scene);
    ASSERT_EQ(s.size(), 2);
    total += s.bonds.size();
  }
  EXPECT_NEAR(total / 10.0, 50.0, 20.0);
}

TEST(InitialState, LatticesAreOneBodyBetweenWalls) {
  Scene scene;
  scene.initial.kind = InitialKind::column;
  scene.initial.column_layers = 4;
  scene.initial.column_missing = 5;
  const State s = build(scene);
  ASSERT_EQ(s.size(), 11);
  for (int id : s.aggregate) EXPECT_EQ(id, 0);
  EXPECT_DOUBLE_EQ(s.walls.bottom, 0.0);
  EXPECT_DOUBLE_EQ(s.walls.top, 4.0);
  scene.initial.kind = InitialKind::tetrahedron;
  EXPECT_EQ(build(scene).size(), 4);
}

TEST(InitialState, SlabHasNoWallsAndNoMembershipYet) {
  Scene scene;
  scene.initial.kind = InitialKind::tetrahedron;
  scene.loading.model = LoadingModel::slab;
  const State s = build(scene);
  EXPECT_FALSE(s.has_walls);
  EXPECT_TRUE(s.slab.empty());
}

TEST(InitialState, RandomBulkBoxFromPhi) {
  Scene scene;
  scene.initial.kind = InitialKind::random;
  scene.loading.model = LoadingModel::bulk;
  scene.system.N = 300;
  scene.initial.phi = 0.25;
  const State s = build(scene);
  ASSERT_EQ(s.size(), 300);
  EXPECT_TRUE(s.box.periodic_z);
  EXPECT_FALSE(s.has_walls);
  EXPECT_NEAR(300 * (std::numbers::pi / 6.0) / s.box.length.prod(), 0.25, 1e-12);
  EXPECT_GE(testing::min_pair_distance(s.position, s.box), 1.0 - 1e-9);
  for (int i = 0; i < s.size(); ++i) EXPECT_EQ(s.aggregate[i], i);
}

TEST(InitialState, RandomColumnInPiston) {
  Scene scene;
  scene.initial.kind = InitialKind::random;
  scene.system.N = 200;
  scene.initial.phi = 0.2;
  const State s = build(scene);
  const auto [lo, hi] = z_range(s);
  EXPECT_GE(lo, 0.5);
  const double phi = 200 * (std::numbers::pi / 6.0) / (scene.box.Lx * scene.box.Ly * s.walls.height());
  EXPECT_NEAR(phi, 0.2, 0.02);
}

TEST(InitialState, FromFile) {
  const auto path = std::filesystem::temp_directory_path() / ("oedo_state_" + std::to_string(::getpid()) + ".txt");
  std::ofstream(path) << "5 5 0.5 1 0 0 0 2\n5 5 1.5 0 1 0 0 2\n";
  Scene scene;
  scene.initial.kind = InitialKind::file;
  scene.initial.file = path.string();
  const State s = build(scene);
  std::filesystem::remove(path);
  ASSERT_EQ(s.size(), 2);
  EXPECT_EQ(s.aggregate, (std::vector<int>{2, 2}));
  EXPECT_NEAR(s.orientation[1].x(), 1.0, 1e-15);
  EXPECT_GT(s.bonds.size(), 10);
}

TEST(InitialState, ImpossiblePinsNameTheKeys) {
  Scene scene;
  scene.initial.kind = InitialKind::two_spheres;
  scene.system.pins_per_sphere = 300;
  try {
    build(scene);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("system.n_t"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace oedo
