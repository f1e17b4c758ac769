// Enthalpy::near_contacts: exactly the pairs within 2a + margin (minimum image) and the spheres
// within a + margin of each wall, against a search over all pairs.
#include <gtest/gtest.h>

#include <random>
#include <set>
#include <utility>

#include "oedo/energy/enthalpy.hpp"

namespace oedo {
namespace {

TEST(NearContacts, AreThePairsAndWallSpheresWithinTheMargin) {
  Scene scene;
  scene.bonds.mode = BondMode::none;
  const Model m = Model::from_scene(scene);
  State s;
  s.box.length = Eigen::Vector3d(4.5, 5.0, 0.0);
  s.has_walls = true;
  s.walls = {0.0, 6.0};
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  for (int i = 0; i < 120; ++i) s.position.emplace_back(4.5 * uni(rng), 5.0 * uni(rng), 6.0 * uni(rng));
  s.orientation.assign(s.position.size(), Eigen::Quaterniond::Identity());
  s.aggregate.assign(s.position.size(), 0);
  s.bonds = BondList(s.size(), 0);

  for (double margin : {0.05, 0.2, 0.7}) {
    const NearContacts near = Enthalpy(m, 0.0).near_contacts(s, margin);
    std::set<std::pair<int, int>> want, got(near.pairs.begin(), near.pairs.end());
    for (int i = 0; i < s.size(); ++i)
      for (int j = i + 1; j < s.size(); ++j)
        if (s.box.minimum_image(s.position[j] - s.position[i]).norm() < 2.0 * m.a + margin) want.insert({i, j});
    EXPECT_EQ(got.size(), near.pairs.size()) << "no pair twice";
    EXPECT_TRUE(got == want) << "margin " << margin << ": " << got.size() << " pairs against " << want.size();
    std::vector<int> bottom, top;
    for (int i = 0; i < s.size(); ++i) {
      if (s.position[i].z() - s.walls.bottom < m.a + margin) bottom.push_back(i);
      if (s.walls.top - s.position[i].z() < m.a + margin) top.push_back(i);
    }
    EXPECT_EQ(near.bottom, bottom);
    EXPECT_EQ(near.top, top);
    EXPECT_FALSE(want.empty());
  }
}

}  // namespace
}  // namespace oedo
