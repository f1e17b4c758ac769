// CheckpointPacer (oedo/io/checkpoint_pacer.hpp): a checkpoint is due once the run has gone on for
// kRatio times as long as the last one took, so copies of a growing file stay a bounded share of
// the run.
#include <gtest/gtest.h>

#include "oedo/io/checkpoint_pacer.hpp"

namespace oedo {
namespace {

using Clock = CheckpointPacer::Clock;
using std::chrono::milliseconds;

TEST(CheckpointPacer, TheFirstCheckpointIsDueAtOnce) {
  const CheckpointPacer pacer;
  EXPECT_TRUE(pacer.due(Clock::now()));
}

TEST(CheckpointPacer, ACheckpointIsDueOnceTheRunHasGoneOnForKRatioTimesItsCost) {
  CheckpointPacer pacer;
  const Clock::time_point start = Clock::now();
  pacer.record(start, start + milliseconds(100));  // a copy of 0.1 s
  const auto after = [&](double copies) {
    return start + milliseconds(100) + milliseconds(static_cast<long>(copies * 100));
  };
  EXPECT_FALSE(pacer.due(after(1.0)));
  EXPECT_FALSE(pacer.due(after(0.99 * CheckpointPacer::kRatio)));
  EXPECT_TRUE(pacer.due(after(CheckpointPacer::kRatio)));
  // A quick copy (a small file) leaves every step due.
  pacer.record(start, start + milliseconds(1));
  EXPECT_TRUE(pacer.due(start + milliseconds(1) + milliseconds(50)));
}

}  // namespace
}  // namespace oedo
