// The bond list's version (bonds.hpp): what lets the bond term's cache tell, in O(1), whether the
// bonds it grouped are still those of the state it is handed.
#include <gtest/gtest.h>

#include <cstdint>

#include "oedo/model/bonds.hpp"

namespace oedo {
namespace {

TEST(BondList, EveryChangeGivesANewVersionAndACopyKeepsIt) {
  BondList a(3, 2);
  const std::uint64_t empty = a.version();
  a.add(Bond{0, 0, 1, 0});
  const std::uint64_t one = a.version();
  EXPECT_NE(one, empty);
  BondList b = a;
  EXPECT_EQ(b.version(), one);
  b.add(Bond{1, 1, 2, 0});
  a.add(Bond{1, 1, 2, 0});  // the same bonds as b, but reached separately: a version of its own
  EXPECT_NE(b.version(), one);
  EXPECT_NE(a.version(), b.version());
  a.clear();
  EXPECT_NE(a.version(), empty) << "cleared is a change too";
}

}  // namespace
}  // namespace oedo
