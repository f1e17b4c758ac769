// keep_freed_heap_memory (oedo/solve/heap_tuning.hpp): blocks of a few megabytes, allocated and
// freed in turn with growing sizes as a Newton iteration's are, must come back from
// the process's own heap. With glibc's defaults the heap is trimmed after them, and a second round
// of the same blocks faults 2048 pages again (measured with the function emptied); kept, it
// faults none.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <cstdlib>
#include <cstring>

#include "oedo/solve/heap_tuning.hpp"

namespace oedo {
namespace {

long minor_faults() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_minflt;
}

/// Allocates, writes and frees blocks of 1, 2, ..., 8 MiB; returns the minor faults it took.
long faults_of_growing_blocks() {
  volatile unsigned char sink = 0;
  const long before = minor_faults();
  for (std::size_t mib = 1; mib <= 8; ++mib) {
    const std::size_t bytes = mib << 20;
    auto* block = static_cast<unsigned char*>(std::malloc(bytes));
    if (block == nullptr) return -1;
    std::memset(block, static_cast<int>(mib), bytes);
    sink = sink + block[bytes / 2];
    std::free(block);
  }
  return minor_faults() - before;
}

TEST(HeapTuning, FreedWorkspaceBlocksAreReusedWithoutFaultingTheirPagesAgain) {
  ASSERT_TRUE(keep_freed_heap_memory());
  faults_of_growing_blocks();  // the heap grows to its size once
  const long faults = faults_of_growing_blocks();
  ASSERT_GE(faults, 0);
  EXPECT_LT(faults, 200) << "minor faults for blocks the heap already held";
}

}  // namespace
}  // namespace oedo
