// The bond pass: each pin used once, shortest first, breaking exactly past l_max, permanent and
// none modes untouched, and the neighbour-structure search equal to testing every pin pair.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

#include "oedo/model/bond_pass.hpp"
#include "support/random_cluster.hpp"

namespace oedo {
namespace {

Model breakable_model() {
  Scene scene;
  scene.bonds.mode = BondMode::breakable;
  return Model::from_scene(scene);
}

/// Two spheres on the z axis with hand-placed pins: sphere 0's pins point up, sphere 1's down.
State two_spheres(double gap, const std::vector<Eigen::Vector3d>& pins0, const std::vector<Eigen::Vector3d>& pins1) {
  State s;
  s.box.length = {11, 11, 0};
  s.position = {{5, 5, 1}, {5, 5, 2 + gap}};
  s.orientation.assign(2, Eigen::Quaterniond::Identity());
  s.aggregate = {0, 1};
  s.pins_per_sphere = static_cast<int>(pins0.size());
  std::vector<Eigen::Vector3d> pins = pins0;
  pins.insert(pins.end(), pins1.begin(), pins1.end());
  s.set_pins(std::move(pins));
  s.bonds = BondList(2, s.pins_per_sphere);
  return s;
}

TEST(BondPass, ShortestCandidateWinsASharedPin) {
  // Pin 0 of sphere 0 (straight up) could bond to either pin of sphere 1; the straight-down pin is
  // closer and must win; the tilted pin then pairs with sphere 0's tilted pin.
  const Eigen::Vector3d up(0, 0, 1), tilted = Eigen::Vector3d(0.3, 0, 1).normalized();
  const Eigen::Vector3d down(0, 0, -1), tilted_down = Eigen::Vector3d(0.3, 0, -1).normalized();
  State s = two_spheres(0.0, {up, tilted}, {tilted_down, down});
  const Model m = breakable_model();
  const BondPassReport r = create_bonds(s, m);
  ASSERT_EQ(r.created, 2);
  EXPECT_EQ(s.bonds.bonds()[0], (Bond{0, 0, 1, 1}));  // shortest: up-down, length 0
  EXPECT_EQ(s.bonds.bonds()[1], (Bond{0, 1, 1, 0}));
}

TEST(BondPass, NoPinHoldsTwoBondsAndSearchEqualsAllPinPairs) {
  const Model m = breakable_model();
  for (std::uint64_t seed : {1u, 2u, 3u, 4u}) {
    State s = testing::random_cluster(seed, m, 12, 0.004, 0.04);
    s.bonds.clear();
    // Many pins per sphere so that pins compete.
    std::mt19937_64 rng(seed);
    s.pins_per_sphere = 60;
    std::vector<Eigen::Vector3d> pins;
    for (int i = 0; i < s.size() * s.pins_per_sphere; ++i) pins.push_back(testing::random_direction(rng));
    s.set_pins(std::move(pins));
    s.bonds = BondList(s.size(), s.pins_per_sphere);
    create_bonds(s, m);
    ASSERT_GT(s.bonds.size(), 0);

    std::set<std::pair<int, int>> used;
    for (const Bond& b : s.bonds.bonds()) {
      EXPECT_TRUE(used.insert({b.i, b.p}).second);
      EXPECT_TRUE(used.insert({b.j, b.q}).second);
      EXPECT_LT(bond_length(s, b, m.a), m.l_a);
    }
    // Reference: every pin pair of the system, sorted by length, accepted greedily.
    struct C { double l; Bond b; };
    std::vector<C> all;
    for (int i = 0; i < s.size(); ++i)
      for (int j = i + 1; j < s.size(); ++j)
        for (int p = 0; p < s.pins_per_sphere; ++p)
          for (int q = 0; q < s.pins_per_sphere; ++q) {
            // The reference bond holds the minimum image of j, as a bond made here must.
            Bond b{i, p, j, q, s.box.image_of(s.position[j] - s.position[i])};
            const double l = bond_length(s, b, m.a);
            if (l < m.l_a) all.push_back({l, b});
          }
    std::sort(all.begin(), all.end(), [](const C& x, const C& y) { return x.l < y.l; });
    BondList reference(s.size(), s.pins_per_sphere);
    for (const C& c : all)
      if (reference.pin_free(c.b.i, c.b.p) && reference.pin_free(c.b.j, c.b.q)) reference.add(c.b);
    EXPECT_EQ(s.bonds.bonds(), reference.bonds()) << "seed " << seed;
  }
}

TEST(BondPass, BreaksExactlyPastMaximumLength) {
  const Model m = breakable_model();
  const Eigen::Vector3d up(0, 0, 1), down(0, 0, -1);
  // Pins face each other, so bond length = centre gap.
  for (double offset : {-1e-9, 1e-9}) {
    State s = two_spheres(m.l_max + offset, {up}, {down});
    s.bonds.add({0, 0, 1, 0});
    const BondPassReport r = break_bonds(s, m);
    EXPECT_EQ(r.broken, offset > 0 ? 1 : 0) << "offset " << offset;
    EXPECT_EQ(s.bonds.size(), offset > 0 ? 0 : 1);
    if (offset > 0) {
      EXPECT_NEAR(r.dissipated, m.E_d, 1e-6 * m.E_d);
    }
  }
}

TEST(BondPass, MostStretchedRuleBreaksOneBondPerPass) {
  Scene scene;
  scene.bonds.breaking = BreakRule::most_stretched;
  const Model m = Model::from_scene(scene);
  const Eigen::Vector3d up(0, 0, 1), down(0, 0, -1);
  const Eigen::Vector3d t1 = Eigen::Vector3d(0.05, 0, 1).normalized(), t2 = Eigen::Vector3d(-0.05, 0, -1).normalized();
  State s = two_spheres(m.l_max + 0.1, {up, t1}, {down, t2});
  s.bonds.add({0, 0, 1, 0});
  s.bonds.add({0, 1, 1, 1});  // longer: tilted pins point apart laterally
  const double longer = bond_length(s, s.bonds.bonds()[1], m.a);
  ASSERT_GT(longer, bond_length(s, s.bonds.bonds()[0], m.a));
  BondPassReport r = break_bonds(s, m);
  EXPECT_EQ(r.broken, 1);
  ASSERT_EQ(s.bonds.size(), 1);
  EXPECT_EQ(s.bonds.bonds()[0], (Bond{0, 0, 1, 0}));
  EXPECT_NEAR(r.dissipated, 0.5 * m.k * (longer - m.l_o) * (longer - m.l_o), 1e-12);
  r = break_bonds(s, m);
  EXPECT_EQ(r.broken, 1);
  EXPECT_EQ(s.bonds.size(), 0);
}

TEST(BondPass, PermanentAndNoneModesNeverChange) {
  for (BondMode mode : {BondMode::permanent, BondMode::none}) {
    Scene scene;
    scene.bonds.mode = mode;
    const Model m = Model::from_scene(scene);
    const Eigen::Vector3d up(0, 0, 1), down(0, 0, -1);
    State s = two_spheres(0.0, {up, up}, {down, down});
    s.bonds.add({0, 0, 1, 0});
    s.position[1].z() += 10.0;  // far past l_max
    const BondPassReport r = bond_pass(s, m);
    EXPECT_FALSE(r.changed());
    EXPECT_EQ(s.bonds.size(), 1);
  }
}

TEST(BondPass, IsDeterministic) {
  const Model m = breakable_model();
  State a = testing::random_cluster(9, m, 12), b = a;
  a.bonds.clear();
  b.bonds.clear();
  create_bonds(a, m);
  create_bonds(b, m);
  EXPECT_EQ(a.bonds.bonds(), b.bonds.bonds());
}

}  // namespace
}  // namespace oedo

namespace oedo {
namespace {

TEST(BondImage, ABondStretchedPastHalfTheBoxKeepsItsPartner) {
  // Sphere 1 sits just across the periodic x face from sphere 0; the bond made there must keep
  // that image while sphere 1 moves away past L/2, where the minimum image would flip.
  Scene scene;
  scene.bonds.mode = BondMode::permanent;
  const Model m = Model::from_scene(scene);
  State s = two_spheres(0.0, {Eigen::Vector3d(-1, 0, 0)}, {Eigen::Vector3d(1, 0, 0)});
  s.position[0] = {0.2, 5, 1};
  s.position[1] = {0.2 - 1.0 + s.box.length.x(), 5, 1};  // touching through the face
  ASSERT_EQ(create_bonds(s, m).created, 1);
  EXPECT_EQ(s.bonds.bonds()[0].image, (std::array<int, 3>{-1, 0, 0}));
  double previous = bond_length(s, s.bonds.bonds()[0], m.a);
  for (int step = 0; step < 80; ++step) {
    s.position[1].x() -= 0.1;  // moving away from sphere 0 through its image
    const double l = bond_length(s, s.bonds.bonds()[0], m.a);
    EXPECT_NEAR(l - previous, 0.1, 1e-9) << "step " << step;
    previous = l;
  }
  EXPECT_GT(previous, 0.5 * s.box.length.x());
}

}  // namespace
}  // namespace oedo
