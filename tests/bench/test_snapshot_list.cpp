// The --snapshots parser the benchmarks share (bench/snapshot_list.hpp): indices from the end, and
// a message that names the bad item and the range.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "../../bench/snapshot_list.hpp"

namespace oedo::bench {
namespace {

std::string error_of(const std::string& list, int usable) {
  try {
    parse_snapshot_list(list, usable);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(SnapshotList, NegativeIndicesCountFromTheEnd) {
  EXPECT_EQ(parse_snapshot_list("0,2,-1,-5", 5), (std::vector<int>{0, 2, 4, 0}));
}

TEST(SnapshotList, AnIndexOutsideTheFileNamesItselfAndTheRange) {
  const std::string e = error_of("1,5", 5);
  EXPECT_NE(e.find("5 is not in [-5, 4]"), std::string::npos) << e;
  EXPECT_NE(error_of("-6", 5).find("-6 is not in"), std::string::npos);
}

TEST(SnapshotList, WhatIsNotAnIntegerIsRefused) {
  for (const std::string bad : {"x", "1,,2", "3a", "", "1,"})
    EXPECT_NE(error_of(bad, 5).find("is not an integer"), std::string::npos) << "'" << bad << "'";
}

TEST(SnapshotList, AFileWithNoUsableSnapshotIsRefused) {
  EXPECT_NE(error_of("0", 0).find("no usable snapshot"), std::string::npos);
}

}  // namespace
}  // namespace oedo::bench
